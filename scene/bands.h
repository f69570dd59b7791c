// The bands and curves every figure and frame shows, built in one place (so that
// Fig. 3, Fig. 4 and the frames cannot disagree on a band): the
// friction envelopes (8)-(10), the GP posterior mean ± z σ (16), the posterior bounds
// (37)-(38), and the true friction, each sampled on a given grid of positions.
#pragma once

#include <vector>

#include "gp/friction_envelope.h"
#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "scene/scene.h"

namespace fasp::scene {

/// n >= 2 evenly spaced values from a to b inclusive.
std::vector<double> Linspace(double a, double b, int n);

/// kEnvelope: μ_envL(s) … μ_envU(s) on s.
Band EnvelopeBand(const gp::FrictionEnvelope& envelope, const std::vector<double>& s,
                  BandKind kind = BandKind::kEnvelope);

/// kPosterior: mean(s) ± z σ(s) with z = Φ⁻¹((1 + level)/2), level in (0, 1). The mean
/// itself goes into *mean when given.
Band PosteriorBand(const gp::PlanningPosterior& posterior, const std::vector<double>& s, double level,
                   Polyline* mean = nullptr);

/// kPosteriorBounds: the planning bounds Lower(s, risk) … Upper(s, risk) (37)-(38).
Band PosteriorBoundsBand(const gp::PlanningPosterior& posterior, const std::vector<double>& s, double risk);

/// The true friction on s (NaN everywhere when the profile is empty: not logged).
Polyline TrueFriction(const gp::FrictionProfile& truth, const std::vector<double>& s);

}  // namespace fasp::scene
