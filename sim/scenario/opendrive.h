// OpenDRIVE road files (ASAM OpenDRIVE 1.4–1.8, `.xodr`) as the source of a scenario's
// friction envelopes: the <material> records of one lane along one road and, optionally, the
// roads that follow it through <link><successor elementType="road">. Parsed with pugixml;
// every error names the file, the element and its line (ScenarioError, exit 2), e.g.
//   track.xodr:42: <material>: attribute friction = -0.2 is negative
//
// What is read (and nothing else: geometry, elevation and objects are not used):
//   <road id length> <link><successor elementType elementId contactPoint/></link>
//   <lanes><laneSection s> <left|center|right><lane id> <link><successor id/></link>
//                                                       <material sOffset friction surface/>
// A material record holds from its laneSection's s + sOffset to the next record of the lane or
// the section's end. The lane is driven along the road's +s (also a left lane, id > 0).
#pragma once

#include <string>
#include <vector>

#include "gp/friction_envelope.h"

namespace fasp::sim {

/// One <material> record of the driven lane, in road-chain coordinates.
struct LaneMaterial {
  /// Start along the followed roads (first road's s = 0 at 0) [m].
  double s_m = 0.0;
  /// Its `friction` attribute (has_friction false when absent).
  double friction = 0.0;
  bool has_friction = false;
  /// Its `surface` attribute ("" when absent).
  std::string surface;
  /// Its line in the file.
  int line = 0;
};

/// One laneSection of the driven lane along the followed roads.
struct LaneSectionSpan {
  double start_m = 0.0, end_m = 0.0;
  int line = 0;
  std::vector<LaneMaterial> materials;
};

/// The driven lane along the followed roads.
struct OpenDriveLane {
  /// The roads driven, in order ("1", "2", ...), and the lane id on each.
  std::vector<std::string> road_ids;
  std::vector<int> lane_ids;
  /// Sum of the roads' `length` [m].
  double length_m = 0.0;
  std::vector<LaneSectionSpan> sections;
  bool HasMaterials() const;
};

/// Reads lane `lane_id` of road `road_id` and up to `follow_successors` roads after it (each
/// through its <successor elementType="road" contactPoint="start">; the lane continues as the
/// lane's own <link><successor id> of the road's last laneSection, else with the same id).
/// Throws ScenarioError (file:line: <element>: ...) for a file that is not XML or has no
/// <OpenDRIVE> root, a missing road or lane, a bad or missing attribute, laneSections or
/// materials out of order, a negative friction, or a successor that is not a road entered at
/// its start (a junction, contactPoint="end") or that returns to a road already driven.
OpenDriveLane ReadOpenDriveLane(const std::string& text, const std::string& file, const std::string& road_id,
                                int lane_id, int follow_successors);

/// A surface code's envelope (the class table, assets/roads/surface_classes.toml).
struct SurfaceClass {
  std::string code;
  double lower = 0.0, upper = 0.0;
};

/// How material records become friction envelopes.
struct MaterialMapping {
  /// true: a record's `surface` through `classes`; false: its `friction` ± half_width.
  bool by_surface = false;
  double half_width = 0.1;
  std::vector<SurfaceClass> classes;
  /// Sigmoid scale of each change between records (EnvelopeStep::width_m) [m].
  double transition_width_m = 1.0;
};

/// The envelope along the lane: level 0 (lower/upper) is the first record's when it starts at
/// the chain's start, else `outside`'s; each change of level (a record whose envelope differs
/// from the one before, or a laneSection without records, which takes `outside`'s level)
/// becomes a step at its start. Throws ScenarioError at the record (file:line: <material>: ...)
/// for a friction whose lower envelope friction − half_width would not be positive, a missing
/// attribute the mapping needs, or a surface code the table does not have.
gp::FrictionEnvelope LaneEnvelope(const OpenDriveLane& lane, const MaterialMapping& mapping,
                                  const gp::FrictionEnvelope& outside, const std::string& file);

}  // namespace fasp::sim
