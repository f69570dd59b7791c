// Vehicle outlines (see vehicle_shape.h).
#include "render/vehicle_shape.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace fasp::render {

namespace {
void Positive(const char* name, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("VehicleShape.") + name + " = " + std::to_string(v) +
                                "; must be finite and > 0");
  }
}

void Wheel(Axes& axes, double cx, double cy, double r, Color fill, Color edge) {
  constexpr int kN = 20;
  std::vector<double> x(kN), y(kN);
  for (int i = 0; i < kN; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kN;
    x[i] = cx + r * std::cos(a);
    y[i] = cy + r * std::sin(a);
  }
  axes.Polygon(x, y, ShapeStyle{.fill = fill, .stroke = edge, .stroke_width_px = 1.0f});
}
}  // namespace

void VehicleShape::Validate() const {
  Positive("length_m", length_m);
  Positive("width_m", width_m);
  Positive("height_m", height_m);
  Positive("wheelbase_m", wheelbase_m);
  Positive("front_overhang_m", front_overhang_m);
  Positive("wheel_radius_m", wheel_radius_m);
  if (wheelbase_m + front_overhang_m > length_m) {
    throw std::invalid_argument(
        "VehicleShape: wheelbase_m + front_overhang_m = " + std::to_string(wheelbase_m + front_overhang_m) +
        " exceeds length_m = " + std::to_string(length_m));
  }
  if (2.0 * wheel_radius_m >= height_m) {
    throw std::invalid_argument("VehicleShape: 2 × wheel_radius_m = " + std::to_string(2.0 * wheel_radius_m) +
                                " must be < height_m = " + std::to_string(height_m));
  }
}

void DrawVehicleTop(Axes& axes, double front_m, double center_y_m, const VehicleShape& v) {
  v.Validate();
  const double rear = front_m - v.length_m, hw = 0.5 * v.width_m;
  const Color tyre = Color::Hex(0x222222);
  // Tyres first (they peek out under the body at the axles).
  const double fa = front_m - v.front_overhang_m, ra = fa - v.wheelbase_m;
  const double tl = 2.0 * v.wheel_radius_m, tw = 0.22;
  for (double ax : {fa, ra}) {
    for (double side : {-1.0, 1.0}) {
      const double y0 = center_y_m + side * (hw - 0.02);
      axes.Rect(ax - 0.5 * tl, y0 - 0.5 * tw, ax + 0.5 * tl, y0 + 0.5 * tw,
                ShapeStyle{.fill = tyre, .stroke = Color{0, 0, 0, 0}});
    }
  }
  // Body: an octagon with chamfered corners.
  const double c = 0.18 * v.width_m;
  const double bx[] = {rear + c, front_m - c, front_m, front_m, front_m - c, rear + c, rear, rear};
  const double by[] = {center_y_m - hw, center_y_m - hw, center_y_m - hw + c, center_y_m + hw - c,
                       center_y_m + hw, center_y_m + hw, center_y_m + hw - c, center_y_m - hw + c};
  axes.Polygon(bx, by,
               ShapeStyle{.fill = v.body, .stroke = v.outline, .stroke_width_px = 1.25f, .label = v.label});
  // Windscreen and rear window (darker glass).
  const Color glass = Color::Hex(0x2B3440, 0.85);
  const double ws0 = front_m - 0.30 * v.length_m, ws1 = ws0 + 0.10 * v.length_m;
  const double wx[] = {ws0, ws1, ws1, ws0};
  const double wy[] = {center_y_m - 0.80 * hw, center_y_m - 0.70 * hw, center_y_m + 0.70 * hw,
                       center_y_m + 0.80 * hw};
  axes.Polygon(wx, wy, ShapeStyle{.fill = glass, .stroke = Color{0, 0, 0, 0}});
  const double rw0 = rear + 0.12 * v.length_m, rw1 = rw0 + 0.07 * v.length_m;
  const double rx[] = {rw0, rw1, rw1, rw0};
  const double ry[] = {center_y_m - 0.70 * hw, center_y_m - 0.78 * hw, center_y_m + 0.78 * hw,
                       center_y_m + 0.70 * hw};
  axes.Polygon(rx, ry, ShapeStyle{.fill = glass, .stroke = Color{0, 0, 0, 0}});
}

void DrawVehicleSide(Axes& axes, double front_m, double ground_m, const VehicleShape& v) {
  v.Validate();
  const double rear = front_m - v.length_m, r = v.wheel_radius_m;
  const double sill = ground_m + 0.45 * r, belt = ground_m + 0.55 * v.height_m;
  // Lower body (bumper to bumper) and the cabin (a trapezoid) — both convex.
  const double lx[] = {rear, front_m - 0.05, front_m, front_m, rear + 0.05, rear};
  const double ly[] = {sill, sill, sill + 0.1, belt - 0.08, belt, belt - 0.1};
  axes.Polygon(lx, ly,
               ShapeStyle{.fill = v.body, .stroke = v.outline, .stroke_width_px = 1.25f, .label = v.label});
  const double c0 = rear + 0.16 * v.length_m, c1 = front_m - 0.30 * v.length_m;
  const double cx[] = {c0, c1, c1 - 0.12 * v.length_m, c0 + 0.06 * v.length_m};
  const double cy[] = {belt, belt, ground_m + v.height_m, ground_m + v.height_m};
  axes.Polygon(cx, cy,
               ShapeStyle{.fill = v.body.Lighten(0.35), .stroke = v.outline, .stroke_width_px = 1.25f});
  const double fa = front_m - v.front_overhang_m, ra = fa - v.wheelbase_m;
  for (double ax : {fa, ra}) Wheel(axes, ax, ground_m + r, r, Color::Hex(0x222222), palette::kAxis);
}

}  // namespace fasp::render
