#include "residuals/joint_soft_limit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "residuals/residual_term.h"

namespace wavefit::residuals {

std::unique_ptr<ceres::CostFunction> JointSoftLimit::Create(const kinematics::Model& model,
                                                            const FrameBasis& basis_values,
                                                            int chain,
                                                            double weight,
                                                            double margin,
                                                            CoefficientLayout* layout,
                                                            std::vector<double*>* parameter_blocks) {
  std::unique_ptr<JointSoftLimit> cost(new JointSoftLimit());
  cost->sqrt_weight_ = std::sqrt(weight);
  cost->width_ = layout->chain_size(chain);
  const double inf = std::numeric_limits<double>::infinity();
  for (int dof : layout->chain_dofs(chain)) {
    const auto& limits = model.dof_limits(dof);
    // A range narrower than twice the margin keeps its middle as the target.
    const double middle = 0.5 * (limits.lower + limits.upper);
    cost->lower_.push_back(limits.has_position ? std::min(limits.lower + margin, middle) : -inf);
    cost->upper_.push_back(limits.has_position ? std::max(limits.upper - margin, middle) : inf);
  }
  cost->values_ = basis_values.values;
  cost->set_num_residuals(cost->width_);
  parameter_blocks->clear();
  for (int function : basis_values.functions) {
    cost->mutable_parameter_block_sizes()->push_back(cost->width_);
    parameter_blocks->push_back(layout->block(function, chain));
  }
  return cost;
}

bool JointSoftLimit::Evaluate(double const* const* parameters,
                              double* residuals,
                              double** jacobians) const {
  std::vector<double> slope(width_, 0.0);
  for (int p = 0; p < width_; ++p) {
    double q = 0;
    for (size_t b = 0; b < values_.size(); ++b) q += values_[b] * parameters[b][p];
    double excess = 0;
    if (q > upper_[p]) excess = q - upper_[p];
    else if (q < lower_[p]) excess = q - lower_[p];
    residuals[p] = sqrt_weight_ * excess;
    slope[p] = excess != 0 ? sqrt_weight_ : 0.0;
  }
  if (jacobians == nullptr) return true;
  for (size_t b = 0; b < values_.size(); ++b) {
    if (jacobians[b] == nullptr) continue;
    std::fill(jacobians[b], jacobians[b] + width_ * width_, 0.0);
    for (int p = 0; p < width_; ++p) jacobians[b][p * width_ + p] = slope[p] * values_[b];
  }
  return true;
}

namespace {

class JointSoftLimitTerm : public ResidualTerm {
 public:
  JointSoftLimitTerm(double weight, double margin) : weight_(weight), margin_(margin) {}

  int AddTo(const TermContext& context) const override {
    // Samples: every frame and every knot of the finest active level.
    const int finest = context.basis->finest_level();
    std::set<double> samples(context.frame_s.begin(), context.frame_s.end());
    for (int i = 0; i <= (1 << finest); ++i) samples.insert(static_cast<double>(i) / (1 << finest));
    std::vector<int> limited_chains;
    for (int c = 0; c < context.layout->num_chains(); ++c) {
      for (int dof : context.layout->chain_dofs(c)) {
        if (context.model->dof_limits(dof).has_position) {
          limited_chains.push_back(c);
          break;
        }
      }
    }
    int added = 0;
    std::vector<double*> blocks;
    FrameBasis values;
    for (double s : samples) {
      context.basis->EvaluateNonzero(s, 0, &values.functions, &values.values);
      for (int c : limited_chains) {
        auto cost = JointSoftLimit::Create(*context.model, values, c, weight_, margin_, context.layout, &blocks);
        context.problem->AddResidualBlock(cost.release(), nullptr, blocks);
        ++added;
      }
    }
    return added;
  }

 private:
  double weight_;
  double margin_;
};

std::unique_ptr<ResidualTerm> CreateJointSoftLimitTerm(const OptionValues& values, std::string* error) {
  const std::string& mode = values.at("joint_limits");
  if (mode == "none") return nullptr;
  if (mode != "soft") {
    *error = "--joint_limits must be none or soft, got '" + mode + "'";
    return nullptr;
  }
  char* end = nullptr;
  const double weight = std::strtod(values.at("limit_weight").c_str(), &end);
  if (*end != '\0' || !(weight > 0) || !std::isfinite(weight)) {
    *error = "--limit_weight must be a positive number, got '" + values.at("limit_weight") + "'";
    return nullptr;
  }
  const double margin_deg = std::strtod(values.at("limit_margin_deg").c_str(), &end);
  if (*end != '\0' || !(margin_deg >= 0) || margin_deg > 90) {
    *error = "--limit_margin_deg must be between 0 and 90, got '" + values.at("limit_margin_deg") + "'";
    return nullptr;
  }
  return std::make_unique<JointSoftLimitTerm>(weight, margin_deg * M_PI / 180);
}

}  // namespace

WAVEFIT_REGISTER_RESIDUAL_TERM(joint_soft_limit,
                               {"joint_soft_limit",
                                "Soft penalty on joint positions beyond the model's limits.",
                                {{"joint_limits", "soft", "none | soft: penalise joint positions beyond the model's limits (less the margin)."},
                                 {"limit_weight", "100", "Weight of the soft joint-limit penalty per sample (relative to marker residuals in metres)."},
                                 {"limit_margin_deg", "1", "The penalty starts this far inside each joint limit, degrees."}},
                                &CreateJointSoftLimitTerm});

}  // namespace wavefit::residuals
