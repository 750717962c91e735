#include "tools/cli/term_registry.h"

#include <gtest/gtest.h>

#include "residuals/joint_soft_limit.h"

namespace wavefit::tools {
namespace {

const TermRegistration* Find(const std::string& name) {
  for (const auto& term : RegisteredTerms()) {
    if (term.name == name) return &term;
  }
  return nullptr;
}

TEST(TermRegistry, JointSoftLimitFlagsBuildTheTypedTerm) {
  const TermRegistration* term = Find("joint_soft_limit");
  ASSERT_NE(term, nullptr);
  std::string error;
  EXPECT_EQ(
      term->create({{"joint_limits", "none"}, {"limit_weight", "1"}, {"limit_margin_deg", "1"}},
                   &error),
      nullptr);
  EXPECT_TRUE(error.empty());
  const auto created = term->create(
      {{"joint_limits", "soft"}, {"limit_weight", "7"}, {"limit_margin_deg", "2"}}, &error);
  ASSERT_NE(created, nullptr) << error;
  const auto* typed = dynamic_cast<const residuals::JointSoftLimitTerm*>(created.get());
  ASSERT_NE(typed, nullptr);
  EXPECT_DOUBLE_EQ(typed->options().weight, 7);
  EXPECT_DOUBLE_EQ(typed->options().margin, 2 * M_PI / 180);
  EXPECT_EQ(typed->name(), "joint_soft_limit");
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{{"joint_limits", "hard"},
                                                        {"limit_weight", "-1"},
                                                        {"limit_weight", "x"},
                                                        {"limit_margin_deg", "91"}}) {
    TermFlagValues values = {
        {"joint_limits", "soft"}, {"limit_weight", "1"}, {"limit_margin_deg", "1"}};
    values[flag] = value;
    error.clear();
    EXPECT_EQ(term->create(values, &error), nullptr) << flag << "=" << value;
    EXPECT_NE(error.find("--" + flag), std::string::npos) << error;
  }
}

TEST(TermRegistry, CreateTermsUsesDefaultsForMissingFlags) {
  std::vector<std::shared_ptr<const residuals::ResidualTerm>> terms;
  std::string error;
  ASSERT_TRUE(CreateTerms({}, &terms, &error)) << error;
  ASSERT_EQ(terms.size(), 1u) << "soft joint limits are on by default";
  EXPECT_EQ(terms[0]->name(), "joint_soft_limit");
  terms.clear();
  ASSERT_TRUE(CreateTerms({{"joint_limits", "none"}}, &terms, &error)) << error;
  EXPECT_TRUE(terms.empty());
  EXPECT_FALSE(CreateTerms({{"joint_limits", "maybe"}}, &terms, &error));
  EXPECT_NE(error.find("--joint_limits"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::tools
