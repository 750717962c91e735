// wavefit basis: prints the refinement matrix P^J, the wavelet matrix Q^J or the Gram matrix G^J
// of the degree-M endpoint-interpolating B-splines as CSV, or samples every B-spline and wavelet
// of level J (the data of the paper's Fig. 2).

#include <gflags/gflags.h>

#include <Eigen/Core>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "basis/bspline.h"
#include "basis/wavelet.h"
#include "tools/cli/command.h"

DEFINE_string(
    matrix,
    "",
    "P | Q | G: print that matrix as CSV (%.17g). P and Q: rows = the NumBSplines(M, J+1) "
    "B-splines of level J+1, columns = the 2^J+M B-splines of level J (P) or the 2^J "
    "wavelets of level J at unit L2 norm (Q). G: the Gram matrix of level J itself "
    "(2^J+M square) of the --derivative-th derivatives.");
DEFINE_int32(samples,
             0,
             "Print a header and N rows t,phi_0..,psi_0..: every B-spline of level J and every "
             "unit-norm wavelet of level J (the --derivative-th derivative) at N equally spaced "
             "t in [0, 1].");
DEFINE_int32(derivative,
             0,
             "Derivative order r (0 <= r <= M) for --matrix=G and --samples (d/dt, t in [0, 1]).");

namespace wavefit::tools {
namespace {

const char kName[] = "basis";
constexpr int kMaxMatrixLevel = 10;  // Dense CSV output: at J = 10, 2051 x 1027 entries for P.
constexpr int kMaxSamples = 1000000;

// --degree and --level are shared with `wavefit fit` and read by name, so this file does not
// depend on where they are defined.
bool IntFlag(const char* name, int* value, std::string* error) {
  std::string text;
  if (!gflags::GetCommandLineOption(name, &text)) {
    *error = std::string("flag --") + name + " is not defined in this build";
    return false;
  }
  errno = 0;
  char* end = nullptr;
  const long parsed = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end == text.c_str() || *end != '\0') {
    *error = std::string("--") + name + "=" + text + " is not an integer";
    return false;
  }
  *value = static_cast<int>(parsed);
  return true;
}

void PrintCsv(const Eigen::MatrixXd& matrix) {
  for (int r = 0; r < matrix.rows(); ++r) {
    for (int c = 0; c < matrix.cols(); ++c) {
      std::printf(c == 0 ? "%.17g" : ",%.17g", matrix(r, c));
    }
    std::printf("\n");
  }
}

void PrintSamples(int degree, int level, int samples, int derivative) {
  const int num_bsplines = basis::NumBSplines(degree, level);
  const int num_wavelets = 1 << level;
  const Eigen::SparseMatrix<double> q = basis::WaveletMatrix(degree, level);
  std::printf("t");
  for (int i = 0; i < num_bsplines; ++i) std::printf(",phi_%d", i);
  for (int i = 0; i < num_wavelets; ++i) std::printf(",psi_%d", i);
  std::printf("\n");
  basis::BSplineValues coarse;
  basis::BSplineValues fine;
  Eigen::VectorXd fine_row = Eigen::VectorXd::Zero(basis::NumBSplines(degree, level + 1));
  for (int s = 0; s < samples; ++s) {
    // Dyadic sample points hit knots exactly; the last one is t = 1 exactly.
    const double t = s == samples - 1 ? 1.0 : static_cast<double>(s) / (samples - 1);
    basis::EvaluateBSplines(degree, level, t, derivative, &coarse);
    basis::EvaluateBSplines(degree, level + 1, t, derivative, &fine);
    std::printf("%.17g", t);
    for (int i = 0; i < num_bsplines; ++i) {
      const int k = i - coarse.first;
      std::printf(",%.17g", k >= 0 && k <= degree ? coarse.values(derivative, k) : 0.0);
    }
    fine_row.setZero();
    for (int k = 0; k <= degree; ++k) fine_row[fine.first + k] = fine.values(derivative, k);
    const Eigen::VectorXd wavelets = q.transpose() * fine_row;
    for (int i = 0; i < num_wavelets; ++i) std::printf(",%.17g", wavelets[i]);
    std::printf("\n");
  }
}

int Run(const std::vector<std::string>& args) {
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  int degree = 0;
  int level = 0;
  std::string error;
  if (!IntFlag("degree", &degree, &error) || !IntFlag("level", &level, &error)) {
    return Fail(kName, error);
  }
  if (!basis::IsValidDegree(degree)) {
    return Fail(kName, "--degree=" + std::to_string(degree) + " is out of range [1, 5]");
  }
  if (FLAGS_derivative < 0 || FLAGS_derivative > degree) {
    return Fail(kName,
                "--derivative=" + std::to_string(FLAGS_derivative) + " is out of range [0, " +
                    std::to_string(degree) + "] for --degree=" + std::to_string(degree));
  }
  const bool want_matrix = !FLAGS_matrix.empty();
  const bool want_samples = FLAGS_samples != 0;
  if (want_matrix == want_samples) {
    return Fail(kName, "give exactly one of --matrix=P|Q|G and --samples=N");
  }
  if (want_matrix) {
    if (FLAGS_matrix != "P" && FLAGS_matrix != "Q" && FLAGS_matrix != "G") {
      return Fail(kName, "--matrix=" + FLAGS_matrix + " is not one of P, Q, G");
    }
    if (level < 0 || level > kMaxMatrixLevel) {
      return Fail(kName,
                  "--level=" + std::to_string(level) + " is out of range [0, " +
                      std::to_string(kMaxMatrixLevel) + "] for --matrix (dense CSV output)");
    }
    if (FLAGS_matrix != "G" && FLAGS_derivative != 0) {
      return Fail(kName, "--derivative applies to --matrix=G and --samples only");
    }
    if (FLAGS_matrix == "P") PrintCsv(Eigen::MatrixXd(basis::RefinementMatrix(degree, level)));
    if (FLAGS_matrix == "Q") PrintCsv(Eigen::MatrixXd(basis::WaveletMatrix(degree, level)));
    if (FLAGS_matrix == "G") {
      PrintCsv(Eigen::MatrixXd(basis::GramMatrix(degree, level, FLAGS_derivative)));
    }
    return 0;
  }
  if (FLAGS_samples < 2 || FLAGS_samples > kMaxSamples) {
    return Fail(kName,
                "--samples=" + std::to_string(FLAGS_samples) + " is out of range [2, " +
                    std::to_string(kMaxSamples) + "]");
  }
  if (level < 0 || level > basis::kMaxLevel - 1) {
    return Fail(kName,
                "--level=" + std::to_string(level) + " is out of range [0, " +
                    std::to_string(basis::kMaxLevel - 1) + "] for --samples");
  }
  PrintSamples(degree, level, FLAGS_samples, FLAGS_derivative);
  return 0;
}

}  // namespace

WAVEFIT_REGISTER_COMMAND(basis,
                         Command{kName,
                                 "Print the B-spline/wavelet matrices P, Q, G of a level as CSV, "
                                 "or sample its B-splines and wavelets.",
                                 "--degree=M --level=J (--matrix=P|Q|G [--derivative=R] | "
                                 "--samples=N [--derivative=R])",
                                 __FILE__,
                                 {"degree", "level"},
                                 Run});

}  // namespace wavefit::tools
