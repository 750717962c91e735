#include "core/pipeline/option_table.h"

#include <gtest/gtest.h>

#include <set>

namespace wavefit::core {
namespace {

TEST(FitOptionTable, NamesAreUniqueAndEachHasOneLineOfDoc) {
  std::set<std::string> names;
  for (const OptionSpec& spec : FitOptionTable()) {
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
    EXPECT_FALSE(spec.doc.empty()) << spec.name;
    EXPECT_EQ(spec.doc.find('\n'), std::string::npos) << spec.name;
    EXPECT_TRUE(spec.set && spec.get) << spec.name;
  }
  EXPECT_GT(names.size(), 50u);
}

// The defaults are the request's own: setting each option to the default the table shows
// leaves a default request unchanged, option for option.
TEST(FitOptionTable, EveryDefaultReadsBackToTheDefaultRequest) {
  const FitRequest defaults;
  FitRequest request;
  for (const OptionSpec& spec : FitOptionTable()) {
    std::string error;
    ASSERT_TRUE(spec.set(OptionDefault(spec), &request, &error)) << spec.name << ": " << error;
  }
  for (const OptionSpec& spec : FitOptionTable()) {
    EXPECT_EQ(spec.get(request), spec.get(defaults)) << spec.name;
  }
  EXPECT_EQ(OptionValues(request), OptionValues(defaults));
}

TEST(FitOptionTable, SetsTheFieldInItsUnit) {
  FitRequest request;
  std::string error;
  ASSERT_TRUE(SetFitOption("tolerance_mm", "2.5", "--", &request, &error)) << error;
  EXPECT_DOUBLE_EQ(request.fit.refinement.tolerance_m, 2.5e-3);
  ASSERT_TRUE(SetFitOption("sigma_threshold_deg", "90", "--", &request, &error)) << error;
  EXPECT_DOUBLE_EQ(request.sigma_threshold_rad, M_PI / 2);
  ASSERT_TRUE(SetFitOption("lambda", "auto", "--", &request, &error)) << error;
  EXPECT_TRUE(request.auto_lambda);
  ASSERT_TRUE(SetFitOption("lambda", "3e-12", "--", &request, &error)) << error;
  EXPECT_FALSE(request.auto_lambda);
  EXPECT_DOUBLE_EQ(request.fit.prior.lambda, 3e-12);
  // The trust region and the tolerances go to the batch solve and the per-frame IK alike.
  ASSERT_TRUE(SetFitOption("trust_region", "dogleg", "--", &request, &error)) << error;
  EXPECT_EQ(request.fit.solver.ceres.trust_region_strategy_type, ceres::DOGLEG);
  EXPECT_EQ(request.fit.frame_ik.solver.trust_region_strategy_type, ceres::DOGLEG);
  EXPECT_EQ(FindFitOption("trust_region")->get(request), "dogleg");
  // A loss given explicitly is the per-frame IK's too.
  ASSERT_TRUE(SetFitOption("robust_loss", "huber", "--", &request, &error)) << error;
  EXPECT_EQ(request.fit.frame_ik.loss.type, LossType::kHuber);
  ASSERT_TRUE(SetFitOption("export", "mjlab_npz,unitree_csv", "--", &request, &error)) << error;
  EXPECT_EQ(FindFitOption("export")->get(request), "mjlab_npz,unitree_csv");
}

TEST(FitOptionTable, BadValuesAreOneLineErrorsNamingTheOption) {
  FitRequest request;
  std::string error;
  EXPECT_FALSE(SetFitOption("lambda", "x", "--", &request, &error));
  EXPECT_EQ(error, "--lambda must be a number or auto, got 'x'");
  EXPECT_FALSE(SetFitOption("method", "magic", "", &request, &error));
  EXPECT_EQ(error, "method must be wavelet, bspline or sequential, got 'magic'");
  EXPECT_FALSE(SetFitOption("self_check", "-1", "--", &request, &error));
  EXPECT_EQ(error, "--self_check must be 0..1000, got -1");
  EXPECT_FALSE(SetFitOption("max_rounds", "2.5", "--", &request, &error));
  EXPECT_EQ(error, "--max_rounds must be an integer, got '2.5'");
  EXPECT_FALSE(SetFitOption("rate", "nan", "--", &request, &error));
  EXPECT_NE(error.find("--rate"), std::string::npos);
  EXPECT_FALSE(SetFitOption("no_such_option", "1", "--", &request, &error));
  EXPECT_EQ(error, "unknown option '--no_such_option'");
}

// The library's errors name its fields; a front end shows the option that sets each.
TEST(FitOptionTable, ValidationErrorsNameTheOptions) {
  FitRequest request;
  std::string error;
  ASSERT_TRUE(SetFitOption("coarse_level", "13", "--", &request, &error)) << error;
  EXPECT_FALSE(request.IsValid(&error, "--"));
  EXPECT_EQ(error.rfind("--coarse_level", 0), 0u) << error;
  EXPECT_EQ(InOptionNames("window_seconds must be >= 0", ""), "window_seconds must be >= 0");
  EXPECT_EQ(InOptionNames("overlap_seconds must be > 0", "--"), "--window_overlap_seconds must be > 0");
  // One option may set several fields: each names it.
  FitRequest scaled;
  ASSERT_TRUE(SetFitOption("robust_scale_mm", "-1", "--", &scaled, &error)) << error;
  EXPECT_FALSE(scaled.IsValid(&error, "--"));
  EXPECT_EQ(error, "--robust_scale_mm must be > 0");
}

}  // namespace
}  // namespace wavefit::core
