// Diagnostic replay of MPC solver failures in closed-loop AEB runs:
// runs the AEB closed loop of sim/run/closed_loop.cpp (supervisor + plant at the
// scenario's rates, the truth of each run seed) with a recording decorator around the
// chosen backend, and for every update whose solve did not succeed re-solves the same
// problem with every backend, cold and warm (the supervisor's shifted warm start), and
// reports each status, iteration count, the full-braking rollout's terminal margin and
// what the problem needs (V_N² bound vs the lowest reachable V_N²). `--dump` prints each
// failing problem as a C++ initializer for the regression tests.
//
//   fasp_solver_failures_bench --scenario F [--runs 50] [--seed S] [--solver fast] [--dump]
//                              [--verbose]
//
// Roads with steep friction steps: bench/solver_failures_roads/*.toml. Finding:
// every failing problem there is infeasible for both backends, cold and warm, with the same
// least feasible terminal bound (--verbose bisects it); see the conformance test "a steep
// friction step entering the horizon is infeasible for every backend".
//
// Not a timing benchmark (no Google Benchmark registration): a tool that shares the
// bench/ build rule. AEB (obstacle) and ACC (lead) as in sim/run/closed_loop.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controller/mpc_problem.h"
#include "controller/mpc_solver.h"
#include "controller/supervisor.h"
#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "sim/plant/lead_vehicle.h"
#include "sim/plant/vehicle_plant.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"

namespace fc = fasp::controller;

namespace {

// Delegates to a backend and keeps the last problem and warm start it was given.
class Recorder final : public fc::MpcSolver {
 public:
  explicit Recorder(std::unique_ptr<fc::MpcSolver> inner) : inner_(std::move(inner)) {}
  std::string_view name() const override { return inner_->name(); }
  void Solve(const fc::MpcProblem& p, const fc::MpcSolution* warm, fc::MpcSolution* s) override {
    last_problem = p;
    have_warm = warm != nullptr;
    if (warm) last_warm = *warm;
    inner_->Solve(p, warm, s);
  }
  fc::MpcProblem last_problem;
  fc::MpcSolution last_warm;
  bool have_warm = false;

 private:
  std::unique_ptr<fc::MpcSolver> inner_;
};

// Lowest reachable V_N (full braking rollout with the (40d) projection, as the supervisor's
// CertainlyInfeasible) and whether it decelerated monotonically above V_min.
void FullBrakeRollout(const fc::MpcProblem& p, double* v_end, double* v_stop, bool* monotone) {
  double v = p.initial_speed_mps, a = p.initial_accel_mps2;
  *monotone = true;
  *v_stop = NAN;
  for (int i = 0; i < p.intervals; ++i) {
    double vn, an;
    fc::Rk4Step(p, v, a, -p.gravity_mps2 * p.mu_lower[i], &vn, &an);
    if (i + 1 < p.intervals)
      an = std::max(an, -std::max(p.comfort_accel_mps2, p.gravity_mps2 * p.mu_lower[i + 1]));
    if (!(vn <= v) || !(vn >= p.min_speed_mps)) *monotone = false;
    v = vn;
    a = an;
    if (i + 1 == p.stop_node) *v_stop = v;
  }
  *v_end = v;
}

void PrintVector(const char* name, const std::vector<double>& x) {
  std::printf("  p.%s = {", name);
  for (std::size_t i = 0; i < x.size(); ++i) std::printf("%s%.17g", i ? ", " : "", x[i]);
  std::printf("};\n");
}

void Dump(const fc::MpcProblem& p, const fc::MpcSolution* warm) {
  std::printf("  // ---- problem\n");
  std::printf("  p.Resize(%d);\n  p.step_m = %.17g;\n  p.gravity_mps2 = %.17g;\n", p.intervals, p.step_m,
              p.gravity_mps2);
  std::printf("  p.drag_per_m = %.17g;\n  p.lag_s = %.17g;\n  p.comfort_accel_mps2 = %.17g;\n", p.drag_per_m,
              p.lag_s, p.comfort_accel_mps2);
  std::printf("  p.min_speed_mps = %.17g;\n", p.min_speed_mps);
  std::printf("  p.weights = {%.17g, %.17g, %.17g, %.17g};\n", p.weights.speed, p.weights.input,
              p.weights.slack, p.weights.jerk);
  std::printf("  p.initial_speed_mps = %.17g;\n  p.initial_accel_mps2 = %.17g;\n", p.initial_speed_mps,
              p.initial_accel_mps2);
  PrintVector("ref_speed_mps", p.ref_speed_mps);
  PrintVector("max_speed_mps", p.max_speed_mps);
  PrintVector("mu_lower", p.mu_lower);
  std::printf("  p.terminal = TerminalKind::%s;\n",
              p.terminal == fc::TerminalKind::kTailBound
                  ? "kTailBound"
                  : (p.terminal == fc::TerminalKind::kInHorizonStop ? "kInHorizonStop" : "kNone"));
  std::printf("  p.terminal_speed_sq_bound = %.17g;\n  p.stop_node = %d;\n  p.stop_speed_mps = %.17g;\n",
              p.terminal_speed_sq_bound, p.stop_node, p.stop_speed_mps);
  if (warm) {
    std::printf("  // ---- warm start\n");
    PrintVector("warm.speed_mps", warm->speed_mps);
    PrintVector("warm.accel_mps2", warm->accel_mps2);
    PrintVector("warm.command_mps2", warm->command_mps2);
    PrintVector("warm.slack", warm->slack);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path, solver_name = "fast";
  int runs = 50;
  long long seed = -1;
  bool dump = false, verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scenario")
      scenario_path = next();
    else if (a == "--runs")
      runs = std::atoi(next().c_str());
    else if (a == "--seed")
      seed = std::atoll(next().c_str());
    else if (a == "--solver")
      solver_name = next();
    else if (a == "--dump")
      dump = true;
    else if (a == "--verbose")
      verbose = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (scenario_path.empty()) {
    std::fprintf(stderr,
                 "usage: %s --scenario F [--runs N] [--seed S] [--solver fast|ipopt] [--dump] [--verbose]\n",
                 argv[0]);
    return 2;
  }
  const fasp::sim::Scenario sc = fasp::sim::LoadScenarioFile(scenario_path).base;
  const bool aeb = sc.mode == fasp::sim::Mode::kAeb;
  if (sc.controller_kind != fasp::sim::ControllerKind::kMpc) {
    std::fprintf(stderr, "MPC scenarios only\n");
    return 2;
  }
  const std::uint64_t base_seed = seed >= 0 ? static_cast<std::uint64_t>(seed) : sc.monte_carlo.seed;
  fasp::gp::FrictionField field(sc.friction);
  auto rec_owner = std::make_unique<Recorder>(fc::MakeSolver(solver_name));
  Recorder* rec = rec_owner.get();
  fc::Supervisor sup(sc.controller, field, std::move(rec_owner));
  auto fast = fc::MakeSolver("fast");
  auto ipopt = fc::MakeSolver("ipopt");
  const double dt = sc.sim.plant_step_s;
  const long control_every = std::max(1L, std::lround(1.0 / (sc.sim.control_rate_hz * dt)));
  const long max_steps = std::lround(sc.sim.max_time_s / dt);
  int failures = 0, hits = 0;
  std::map<std::string, int> combos;
  for (int run = 0; run < runs; ++run) {
    const std::uint64_t run_seed = fasp::sim::MixSeed(base_seed, static_cast<std::uint64_t>(run));
    const fasp::gp::FrictionProfile truth = fasp::gp::SampleTrueFriction(
        sc.friction, sc.initial_position_m - 10.0, sc.initial_position_m + sc.sim.road_length_m,
        sc.sim.friction_grid_step_m, run_seed);
    fasp::sim::VehiclePlant plant{fasp::sim::VehicleParams{}};
    plant.Reset(sc.initial_position_m, sc.initial_speed_mps);
    sup.Reset();
    fasp::sim::LeadVehicleParams lp;
    lp.tau_av_s = sc.controller.lag_s;
    lp.drag_per_m = sc.controller.drag_per_m;
    lp.brake_at_m = sc.acc.lead_brake_at_m;
    lp.final_speed_mps = sc.controller.target_speed_mps;
    fasp::sim::LeadVehicle lead(lp);
    if (!aeb) lead.Reset(sc.initial_position_m + sc.acc.initial_gap_m, sc.acc.lead_speed_mps);
    double command = 0.0, done_time = NAN;
    for (long k = 0; k <= max_steps; ++k) {
      const double s = plant.position_m();
      if (k % control_every == 0) {
        fc::EgoState ego{s, plant.speed_mps(), plant.tangential_accel_mps2()};
        fc::StoppingRequirement req;
        if (!aeb) {
          req.kind = fc::StoppingRequirement::Kind::kLead;
          req.lead_position_m = lead.position_m();
          req.lead_speed_mps = lead.speed_mps();
        } else if (s < sc.aeb.braking_start_m) {
          req.kind = fc::StoppingRequirement::Kind::kConstantDistance;
          req.distance_m = sc.aeb.cruise_stopping_distance_m;
        } else {
          req.kind = fc::StoppingRequirement::Kind::kObstacle;
          req.obstacle_m = sc.aeb.stop_at_m;
        }
        const fc::ControlOutput& out = sup.Update(ego, req);
        command = out.command_mps2;
        if (out.solved && out.fallback) {
          ++failures;
          const fc::MpcProblem& p = rec->last_problem;
          const fc::MpcSolution* warm = rec->have_warm ? &rec->last_warm : nullptr;
          double v_end, v_stop;
          bool mono;
          FullBrakeRollout(p, &v_end, &v_stop, &mono);
          fc::MpcSolution sf, sfw, si, siw;
          fast->Solve(p, nullptr, &sf);
          ipopt->Solve(p, nullptr, &si);
          if (warm) {
            fast->Solve(p, warm, &sfw);
            ipopt->Solve(p, warm, &siw);
          }
          combos[std::string("fast ") + std::string(fc::ToString(sf.status)) + "/" +
                 (warm ? std::string(fc::ToString(sfw.status)) : "-") + " ipopt " +
                 std::string(fc::ToString(si.status)) + "/" +
                 (warm ? std::string(fc::ToString(siw.status)) : "-")]++;
          if (verbose)
            std::printf(
                "run %d s=%.3f V=%.4f a=%.4f mode=%s status=%s it=%d | rollout V_N=%.5f "
                "V_stop=%.5f mono=%d need %s=%.6g | fast cold %s(%d) warm %s(%d) | ipopt cold "
                "%s(%d) warm %s(%d) | m0=%.4f mN=%.4f min_m=%.4f\n",
                run, s, ego.speed_mps, p.initial_accel_mps2, std::string(fc::ToString(out.mode)).c_str(),
                std::string(fc::ToString(out.status)).c_str(), sup.plan().iterations, v_end, v_stop,
                mono ? 1 : 0, p.terminal == fc::TerminalKind::kTailBound ? "VN^2<=" : "Vstop<=",
                p.terminal == fc::TerminalKind::kTailBound ? p.terminal_speed_sq_bound : p.stop_speed_mps,
                std::string(fc::ToString(sf.status)).c_str(), sf.iterations,
                warm ? std::string(fc::ToString(sfw.status)).c_str() : "-", warm ? sfw.iterations : 0,
                std::string(fc::ToString(si.status)).c_str(), si.iterations,
                warm ? std::string(fc::ToString(siw.status)).c_str() : "-", warm ? siw.iterations : 0,
                p.mu_lower[0], p.mu_lower[p.intervals],
                *std::min_element(p.mu_lower.begin(), p.mu_lower.end()));
          if (dump) Dump(p, warm);
          if (verbose && p.terminal == fc::TerminalKind::kTailBound) {
            // The least terminal bound V_N² <= b that (40) can meet, by bisection on b with
            // both backends (cold), against the bound required and the rollout's V_N².
            auto least = [&](fc::MpcSolver& solver) {
              fc::MpcProblem q = p;
              fc::MpcSolution x;
              double lo = v_end * v_end, hi = p.max_speed_mps.back() * p.max_speed_mps.back();
              for (int it = 0; it < 30; ++it) {
                q.terminal_speed_sq_bound = 0.5 * (lo + hi);
                solver.Solve(q, nullptr, &x);
                (x.ok() ? hi : lo) = q.terminal_speed_sq_bound;
              }
              return hi;
            };
            std::printf("   least feasible V_N^2: fast %.5f ipopt %.5f | required %.5f | rollout %.5f\n",
                        least(*fast), least(*ipopt), p.terminal_speed_sq_bound, v_end * v_end);
          }
        }
      }
      plant.Step(command, dt, truth);
      const double s1 = plant.position_m();
      if (!aeb) {
        lead.Step(dt, truth);
        if (lead.position_m() - s1 < sc.controller.standstill_gap_m) {
          ++hits;
          break;
        }
        if (lead.final_speed_reached() && plant.speed_mps() <= lead.speed_mps() + 1e-3) {
          if (std::isnan(done_time)) done_time = k * dt;
          if (k * dt - done_time > 1.0) break;
        } else {
          done_time = NAN;
        }
        continue;
      }
      if (plant.speed_mps() <= sc.controller.target_speed_mps && s1 <= sc.aeb.stop_at_m) break;
      if (s1 >= sc.aeb.stop_at_m) {
        ++hits;
        break;
      }
    }
  }
  std::printf("runs %d hits %d solver failures %d (%s)\n", runs, hits, failures, solver_name.c_str());
  std::printf("re-solves of the failing problems (cold/warm):\n");
  for (const auto& [k, c] : combos) std::printf("  %-70s %d\n", k.c_str(), c);
  return 0;
}
