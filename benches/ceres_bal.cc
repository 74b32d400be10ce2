// Minimal Ceres Solver driver for Bundle Adjustment in the Large problems, following Ceres' documented
// simple_bundle_adjuster example (SnavelyReprojectionError, automatic differentiation), used by
// benches/bal_vs_ceres.sh to time packmap's `bal` against Ceres on the same machine (bundle.md §9).
//
// usage: ceres_bal FILE [dense_schur|sparse_schur|iterative_schur] [threads]
// prints one JSON line: solver, threads, iterations, initial_cost, final_cost, seconds (wall time of
// Solve()), minimizer_seconds, termination.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ceres/ceres.h"
#include "ceres/rotation.h"

namespace {

struct BalProblem {
  int num_cameras = 0, num_points = 0, num_observations = 0;
  std::vector<int> camera_index, point_index;
  std::vector<double> observations, parameters;
  double* camera(int i) { return parameters.data() + 9 * i; }
  double* point(int i) { return parameters.data() + 9 * num_cameras + 3 * i; }
};

bool Load(const char* path, BalProblem* p) {
  FILE* f = std::fopen(path, "r");
  if (!f) return false;
  if (std::fscanf(f, "%d %d %d", &p->num_cameras, &p->num_points, &p->num_observations) != 3) return false;
  p->camera_index.resize(p->num_observations);
  p->point_index.resize(p->num_observations);
  p->observations.resize(2 * p->num_observations);
  for (int i = 0; i < p->num_observations; ++i) {
    if (std::fscanf(f, "%d %d %lf %lf", &p->camera_index[i], &p->point_index[i], &p->observations[2 * i],
                    &p->observations[2 * i + 1]) != 4)
      return false;
  }
  p->parameters.resize(9 * p->num_cameras + 3 * p->num_points);
  for (double& v : p->parameters)
    if (std::fscanf(f, "%lf", &v) != 1) return false;
  std::fclose(f);
  return true;
}

// Ceres' SnavelyReprojectionError: P = R(ω)X + t, p = −P/P_z, f(1 + k1 r² + k2 r⁴)p − observed.
struct SnavelyReprojectionError {
  SnavelyReprojectionError(double x, double y) : observed_x(x), observed_y(y) {}
  template <typename T>
  bool operator()(const T* const camera, const T* const point, T* residuals) const {
    T p[3];
    ceres::AngleAxisRotatePoint(camera, point, p);
    p[0] += camera[3];
    p[1] += camera[4];
    p[2] += camera[5];
    const T xp = -p[0] / p[2];
    const T yp = -p[1] / p[2];
    const T r2 = xp * xp + yp * yp;
    const T distortion = 1.0 + r2 * (camera[7] + camera[8] * r2);
    residuals[0] = camera[6] * distortion * xp - observed_x;
    residuals[1] = camera[6] * distortion * yp - observed_y;
    return true;
  }
  static ceres::CostFunction* Create(double x, double y) {
    return new ceres::AutoDiffCostFunction<SnavelyReprojectionError, 2, 9, 3>(new SnavelyReprojectionError(x, y));
  }
  double observed_x, observed_y;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE [dense_schur|sparse_schur|iterative_schur] [threads]\n", argv[0]);
    return 2;
  }
  const std::string solver = argc > 2 ? argv[2] : "dense_schur";
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  BalProblem bal;
  if (!Load(argv[1], &bal)) {
    std::fprintf(stderr, "%s: cannot read the BAL problem\n", argv[1]);
    return 1;
  }
  ceres::Problem problem;
  for (int i = 0; i < bal.num_observations; ++i) {
    problem.AddResidualBlock(
        SnavelyReprojectionError::Create(bal.observations[2 * i], bal.observations[2 * i + 1]), nullptr,
        bal.camera(bal.camera_index[i]), bal.point(bal.point_index[i]));
  }
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // sparse_schur, iterative_schur (conjugate gradients on the reduced camera system with Ceres'
  // Schur–Jacobi preconditioner, its choice for large problems) or dense_schur.
  if (solver == "sparse_schur") {
    options.linear_solver_type = ceres::SPARSE_SCHUR;
  } else if (solver == "iterative_schur") {
    options.linear_solver_type = ceres::ITERATIVE_SCHUR;
    options.preconditioner_type = ceres::SCHUR_JACOBI;
  } else {
    options.linear_solver_type = ceres::DENSE_SCHUR;
  }
  options.num_threads = threads;
  options.max_num_iterations = 100;
  options.minimizer_progress_to_stdout = std::getenv("CERES_BAL_PROGRESS") != nullptr;
  // Points first, then cameras: the Schur complement eliminates the points.
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (int i = 0; i < bal.num_points; ++i) ordering->AddElementToGroup(bal.point(i), 0);
  for (int i = 0; i < bal.num_cameras; ++i) ordering->AddElementToGroup(bal.camera(i), 1);
  options.linear_solver_ordering.reset(ordering);
  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solve(options, &problem, &summary);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary.termination_type == ceres::FAILURE) std::fprintf(stderr, "ceres: %s\n", summary.message.c_str());
  std::printf(
      "{\"solver\": \"%s\", \"threads\": %d, \"iterations\": %d, \"initial_cost\": %.10e, \"final_cost\": %.10e, "
      "\"seconds\": %.4f, \"minimizer_seconds\": %.4f, \"termination\": \"%s\"}\n",
      solver.c_str(), threads, static_cast<int>(summary.iterations.size()) - 1, summary.initial_cost,
      summary.final_cost, seconds, summary.minimizer_time_in_seconds,
      ceres::TerminationTypeToString(summary.termination_type));
  return summary.IsSolutionUsable() ? 0 : 1;
}
