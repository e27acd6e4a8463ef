// Slow stage I checks on the paper's carrier (100 um): a slice of the grid on a reduced drug count, and the
// 130 um / 4,400-drug hard case with a time cap. Label `slow` (tests/CMakeLists.txt).
#include <cmath>

#include <gtest/gtest.h>

#include "stages/impact/impact_model.hpp"
#include "stages/impact/impact_params.hpp"
#include "tests/impact/impact_helpers.hpp"

namespace dpiflow::impact {
namespace {
using testing::expect_consistent;
using testing::run;

Json paper_impact(double diameter, double velocity, double angle_deg, double drug_scale) {
  return Json{{"carrier", {{"material", "lactose"}, {"diameter", diameter}}},
              {"drug", {{"material", "mannitol"}, {"diameter", 2e-6}}},
              {"stiffness", "reduced"},
              {"drug_fraction_scale", drug_scale},
              {"velocity", velocity},
              {"angle", angle_deg * M_PI / 180},
              {"orientation", 0}};
}

// The paper's trends at 45 deg, 5 vs 15 m/s (200 of 2,000 drugs): more fine drug and more deposition, less
// residue at the higher velocity.
TEST(PaperSlice, FasterImpactReleasesAndDepositsMore) {
  const auto slow = run(paper_impact(100e-6, 5, 45, 0.1));
  const auto fast = run(paper_impact(100e-6, 15, 45, 0.1));
  expect_consistent(slow);
  expect_consistent(fast);
  std::printf("5 m/s: fpf_loaded %.3f rpf %.3f dpf %.3f | 15 m/s: fpf_loaded %.3f rpf %.3f dpf %.3f\n",
              slow.fpf_loaded, slow.rpf, slow.dpf, fast.fpf_loaded, fast.rpf, fast.dpf);
  EXPECT_GT(fast.fpf_loaded, slow.fpf_loaded);
  EXPECT_LT(fast.rpf, slow.rpf);
  EXPECT_GT(fast.dpf, slow.dpf);
  EXPECT_EQ(fast.end_reason, "stable");
}

// 130 um carrier with its full 4,394 drugs (the seed's Table 1), capped at 20 us of impact: finite,
// classified.
TEST(HardCasesSlow, LargeCarrierFullDrugCount) {
  Json p = paper_impact(130e-6, 15, 45, 1.0);
  p["max_time"] = 20e-6;
  p["end_window"] = 10e-6;
  const auto o = run(p);
  EXPECT_EQ(o.drug_count, 4394);
  expect_consistent(o);
  EXPECT_GT(o.first_contact, 0);
}

}  // namespace
}  // namespace dpiflow::impact
