// Factorisation and solve times of Eigen's SimplicialLDLT and our SupernodalLdl on one matrix
// (the lower triangle, Matrix Market, as a solve with SolveOptions::ldl_dump_kkt = PREFIX
// writes it to PREFIX.mtx, e.g. `bench/bench_slalom.py --designs opt4 --repeats 1 --options
// '{"solve.ldl_dump_kkt": "kkt_opt4"}'`):
//
//   bench_ldl PREFIX.mtx [repeats] [relaxation: always small small_zeros medium medium_zeros
//                                   large_zeros]
//
// The two are timed alternately so that load from other jobs hits both alike.
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "supernodal_ldl.hpp"

namespace {

bool read_matrix_market(const std::string& path, Eigen::SparseMatrix<double>& lower) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '%') {
  }
  std::istringstream header(line);
  int rows = 0, cols = 0;
  long entries = 0;
  if (!(header >> rows >> cols >> entries)) return false;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(entries);
  for (long e = 0; e < entries; ++e) {
    int i, j;
    double v;
    if (!(in >> i >> j >> v)) return false;
    if (i < j) std::swap(i, j);
    triplets.emplace_back(i - 1, j - 1, v);
  }
  lower.resize(rows, cols);
  lower.setFromTriplets(triplets.begin(), triplets.end());
  lower.makeCompressed();
  return true;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <typename F>
double milliseconds(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

constexpr const char* kUsage =
    "usage: %s MATRIX.mtx [REPEATS] [ALWAYS SMALL SMALL_ZEROS MEDIUM MEDIUM_ZEROS LARGE_ZEROS]\n"
    "\n"
    "Times the analysis, factorisation and solve of Eigen's SimplicialLDLT and our SupernodalLdl\n"
    "on MATRIX.mtx (the lower triangle of a KKT matrix in Matrix Market format, as a solve with\n"
    "SolveOptions.ldl_dump_kkt = PREFIX writes it), alternately, and prints the medians over\n"
    "REPEATS factorisations (default 21), the factor's size, the inertia and the residuals.\n"
    "The six numbers replace the supernodal relaxation bounds (default 1 4 0.5 16 0.1 0.05).\n";

int main(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf(kUsage, argv[0]);
    return 0;
  }
  if (argc < 2 || (argc > 3 && argc != 9)) {
    std::fprintf(stderr, kUsage, argv[0]);
    return 2;
  }
  Eigen::SparseMatrix<double> lower;
  if (!read_matrix_market(argv[1], lower)) {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 1;
  }
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 21;
  morphdrone::SupernodalLdl::Relaxation relaxation;
  if (argc > 8) {
    relaxation.always_merge_columns = std::atoi(argv[3]);
    relaxation.small_columns = std::atoi(argv[4]);
    relaxation.small_zero_fraction = std::atof(argv[5]);
    relaxation.medium_columns = std::atoi(argv[6]);
    relaxation.medium_zero_fraction = std::atof(argv[7]);
    relaxation.large_zero_fraction = std::atof(argv[8]);
  }
  const int n = static_cast<int>(lower.rows());

  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>>
      simplicial;
  morphdrone::SupernodalLdl supernodal(relaxation);
  const double simplicial_analyze = milliseconds([&] { simplicial.analyzePattern(lower); });
  bool analyzed = false;
  const double supernodal_analyze = milliseconds([&] { analyzed = supernodal.analyze(lower); });
  if (!analyzed) {
    std::fprintf(stderr, "analyze failed\n");
    return 1;
  }
  // with the ordering known (what LdlSolver does for a pattern it has seen in this process)
  morphdrone::SupernodalLdl known(relaxation);
  const double known_analyze =
      milliseconds([&] { analyzed = known.analyze(lower, supernodal.position()); });
  if (!analyzed) {
    std::fprintf(stderr, "analyze with the known ordering failed\n");
    return 1;
  }

  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
  Eigen::VectorXd x_simplicial, x_supernodal;
  std::vector<double> factor_s, factor_n, solve_s, solve_n;
  bool ok = true;
  for (int r = 0; r < repeats; ++r) {
    factor_s.push_back(milliseconds([&] { simplicial.factorize(lower); }));
    factor_n.push_back(milliseconds([&] { ok = ok && supernodal.factorize(lower); }));
    solve_s.push_back(milliseconds([&] { x_simplicial = simplicial.solve(b); }));
    solve_n.push_back(milliseconds([&] {
      x_supernodal = b;
      ok = ok && supernodal.solve(x_supernodal);
    }));
  }
  if (!ok || simplicial.info() != Eigen::Success) {
    std::fprintf(stderr, "factorisation failed (simplicial %d)\n", int(simplicial.info()));
    return 1;
  }
  const Eigen::SparseMatrix<double> full = lower.selfadjointView<Eigen::Lower>();
  const int negative_s = static_cast<int>((simplicial.vectorD().array() < 0).count());
  std::printf("%s: n %d, nnz(A lower) %ld\n", argv[1], n, long(lower.nonZeros()));
  // multiply-adds: sum over the columns of L of c (c + 1) / 2, c = nonzeros below the diagonal
  std::printf("nnz(L) %lld (stored with explicit zeros %lld), multiply-adds %.1fM "
              "(supernodal, with the explicit zeros, %.1fM), supernodes %d\n",
              (long long)supernodal.factor_nonzeros(), (long long)supernodal.stored_nonzeros(),
              supernodal.factor_multiply_adds() * 1e-6,
              supernodal.supernodal_multiply_adds() * 1e-6, supernodal.supernodes());
  std::printf("simplicial nnz(L) %ld\n", long(simplicial.matrixL().nestedExpression().nonZeros()));
  std::printf("analyze ms: simplicial %.2f supernodal %.2f (with the ordering known %.2f)\n",
              simplicial_analyze, supernodal_analyze, known_analyze);
  std::printf("factorize median ms over %d: simplicial %.3f supernodal %.3f (%.2fx)\n", repeats,
              median(factor_s), median(factor_n), median(factor_s) / median(factor_n));
  std::printf("solve median ms: simplicial %.3f supernodal %.3f (%.2fx)\n", median(solve_s),
              median(solve_n), median(solve_s) / median(solve_n));
  std::printf("negative pivots: simplicial %d supernodal %d\n", negative_s,
              supernodal.negative_pivots());
  std::printf("max |x_supernodal - x_simplicial| / max |x_simplicial| = %.3e\n",
              (x_supernodal - x_simplicial).cwiseAbs().maxCoeff() /
                  x_simplicial.cwiseAbs().maxCoeff());
  std::printf("relative residual: simplicial %.3e supernodal %.3e\n",
              (full * x_simplicial - b).norm() / b.norm(),
              (full * x_supernodal - b).norm() / b.norm());
  return 0;
}
