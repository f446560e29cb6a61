// The greenhouse paper's experiment (section 4) from its own numbers.
#include <gtest/gtest.h>

#include <cstdio>

#include "greenhouse_experiment.hpp"

namespace daisy::paper {
namespace {

TEST(GreenhousePaper, PlanarEstimatesMatchTheMeasuredTruth) {
  const ExperimentResult result = runGreenhouseExperiment();
  std::fputs(formatExperiment(result).c_str(), stdout);
  ASSERT_EQ(result.cases.size(), 4u);
  for (const CaseResult& c : result.cases) {
    ASSERT_TRUE(c.ok) << "case " << c.name << ": " << c.failure;
    EXPECT_LE(c.planar_error_m(), 0.025) << "case " << c.name;
    EXPECT_LE(c.planar_rotation_error_deg(), 2.0) << "case " << c.name;
    EXPECT_TRUE(c.decomposition.allFinite()) << "case " << c.name;
  }
}

TEST(GreenhousePaper, PlanarMotionKeepsTheVehicleOnTheFloor) {
  const ExperimentResult result = runGreenhouseExperiment();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(result.cases[static_cast<size_t>(k)].planar.z(), 0.0, 1e-12);
}

TEST(GreenhousePaper, UnconstrainedDecompositionTiltsOnThePapersPixels) {
  // Four integer pixels per view: the free decomposition turns by several degrees (DESIGN.md); the
  // planar constraint is what makes the paper's data usable. Recorded here so a change is noticed.
  const ExperimentResult result = runGreenhouseExperiment();
  for (const CaseResult& c : result.cases) {
    EXPECT_GT(c.decomposition_rotation_error_deg(), 2.0) << "case " << c.name;
    EXPECT_LT(c.planar_rotation_error_deg(), c.decomposition_rotation_error_deg()) << "case " << c.name;
  }
}

}  // namespace
}  // namespace daisy::paper
