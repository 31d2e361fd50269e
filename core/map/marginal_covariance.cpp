#include "marginal_covariance.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace zenith::map {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A kept block's place in S.
struct Kept {
  int offset = 0, size = 0;
};

// Sums of dense blocks of S by (row block, column block), row <= column.
class BlockAccumulator {
 public:
  void Add(int row, int column, const Eigen::MatrixXd& block) {
    if (row > column) {
      Add(column, row, block.transpose());
      return;
    }
    const std::uint64_t key =
        (static_cast<std::uint64_t>(row) << 32) | static_cast<std::uint32_t>(column);
    auto [it, inserted] = blocks_.try_emplace(key, block);
    if (!inserted) it->second += block;
  }

  Eigen::SparseMatrix<double> Assemble(const std::vector<Kept>& kept, int n) const {
    std::vector<Eigen::Triplet<double>> triplets;
    for (const auto& [key, block] : blocks_) {
      const Kept& r = kept[key >> 32];
      const Kept& c = kept[key & 0xffffffffu];
      for (int i = 0; i < block.rows(); ++i)
        for (int j = 0; j < block.cols(); ++j) {
          triplets.emplace_back(r.offset + i, c.offset + j, block(i, j));
          if (r.offset != c.offset) triplets.emplace_back(c.offset + j, r.offset + i, block(i, j));
        }
    }
    Eigen::SparseMatrix<double> S(n, n);
    S.setFromTriplets(triplets.begin(), triplets.end());
    return S;
  }

 private:
  std::unordered_map<std::uint64_t, Eigen::MatrixXd> blocks_;
};

// The entries of S^-1 on the pattern of L, for P S P^T = L D L^T (L unit lower, columns
// with sorted rows): Takahashi's recurrence, from the last column to the first,
//   Z_ij = -sum_{k in rows(j)} L_kj Z_ik   (i in rows(j)),
//   Z_jj = 1 / D_j - sum_{k in rows(j)} L_kj Z_kj.
// rows(j) is a clique of the filled graph, so every Z_ik it needs is on the pattern.
class SelectedInverse {
 public:
  SelectedInverse(const Eigen::SparseMatrix<double>& L, const Eigen::VectorXd& D)
      : L_(L), diagonal_(D.size()), values_(L.nonZeros()) {
    const int n = static_cast<int>(D.size());
    for (int j = n - 1; j >= 0; --j) {
      const int begin = L_.outerIndexPtr()[j], end = L_.outerIndexPtr()[j + 1];
      const int* rows = L_.innerIndexPtr();
      const double* l = L_.valuePtr();
      for (int a = begin; a < end; ++a) {
        const int i = rows[a];
        double z = 0.0;
        for (int b = begin; b < end; ++b) z -= l[b] * At(i, rows[b]);
        values_[a] = z;
      }
      double z = 1.0 / D[j];
      for (int b = begin; b < end; ++b) z -= l[b] * values_[b];
      diagonal_[j] = z;
    }
  }

  // Z_ik for (i, k) on the pattern (or the diagonal).
  double At(int i, int k) const {
    if (i == k) return diagonal_[k];
    if (i < k) std::swap(i, k);
    const int* begin = L_.innerIndexPtr() + L_.outerIndexPtr()[k];
    const int* end = L_.innerIndexPtr() + L_.outerIndexPtr()[k + 1];
    const int* it = std::lower_bound(begin, end, i);
    return it != end && *it == i ? values_[it - L_.innerIndexPtr()] : 0.0;
  }

 private:
  const Eigen::SparseMatrix<double>& L_;
  Eigen::VectorXd diagonal_;
  std::vector<double> values_;  // Z on L's pattern, in L's order
};

}  // namespace

bool MarginalCovariances(const ceres::Problem& problem,
                         const std::vector<const double*>& eliminated,
                         const std::vector<const double*>& wanted,
                         std::vector<Eigen::MatrixXd>* covariances, std::string* why) {
  const auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  std::unordered_map<const double*, int> eliminated_index, kept_index;
  for (std::size_t i = 0; i < eliminated.size(); ++i)
    eliminated_index[eliminated[i]] = static_cast<int>(i);
  std::vector<double*> blocks;
  problem.GetParameterBlocks(&blocks);
  std::vector<Kept> kept;
  int n = 0;
  for (double* block : blocks) {
    if (eliminated_index.count(block) || problem.IsParameterBlockConstant(block)) continue;
    const int size = problem.ParameterBlockTangentSize(block);
    if (size == 0) continue;
    kept_index[block] = static_cast<int>(kept.size());
    kept.push_back({n, size});
    n += size;
  }
  for (const double* block : wanted)
    if (!kept_index.count(block)) return fail("a wanted parameter block is constant or eliminated");
  covariances->clear();
  if (wanted.empty()) return true;  // a map of its reference alone: nothing to compute

  // Residuals by the eliminated block they touch (-1: none).
  std::vector<ceres::ResidualBlockId> residuals;
  problem.GetResidualBlocks(&residuals);
  std::vector<std::vector<ceres::ResidualBlockId>> by_eliminated(eliminated.size() + 1);
  std::vector<double*> parameters;
  for (const ceres::ResidualBlockId id : residuals) {
    problem.GetParameterBlocksForResidualBlock(id, &parameters);
    int owner = -1;
    for (double* p : parameters) {
      if (const auto it = eliminated_index.find(p); it != eliminated_index.end()) {
        if (owner >= 0 && owner != it->second)
          return fail("a residual touches two eliminated parameter blocks");
        owner = it->second;
      }
    }
    by_eliminated[owner < 0 ? eliminated.size() : owner].push_back(id);
  }

  BlockAccumulator S;
  std::vector<double> residual_values;
  std::vector<RowMajor> jacobians;
  std::vector<double*> jacobian_pointers;
  for (std::size_t e = 0; e <= eliminated.size(); ++e) {
    const bool has_eliminated = e < eliminated.size();
    const int e_size = has_eliminated && !problem.IsParameterBlockConstant(eliminated[e])
                           ? problem.ParameterBlockTangentSize(eliminated[e])
                           : 0;
    Eigen::MatrixXd H_ee = Eigen::MatrixXd::Zero(e_size, e_size);
    std::unordered_map<int, Eigen::MatrixXd> H_ek;  // by kept block
    for (const ceres::ResidualBlockId id : by_eliminated[e]) {
      problem.GetParameterBlocksForResidualBlock(id, &parameters);
      const int m = problem.GetCostFunctionForResidualBlock(id)->num_residuals();
      residual_values.resize(m);
      jacobians.resize(parameters.size());
      jacobian_pointers.assign(parameters.size(), nullptr);
      std::vector<int> kept_of(parameters.size(), -2);  // -1: the eliminated block
      for (std::size_t p = 0; p < parameters.size(); ++p) {
        if (const auto it = kept_index.find(parameters[p]); it != kept_index.end()) {
          kept_of[p] = it->second;
        } else if (has_eliminated && parameters[p] == eliminated[e] && e_size > 0) {
          kept_of[p] = -1;
        } else {
          continue;  // constant
        }
        jacobians[p].resize(m, problem.ParameterBlockTangentSize(parameters[p]));
        jacobian_pointers[p] = jacobians[p].data();
      }
      double cost = 0.0;
      if (!problem.EvaluateResidualBlock(id, true, &cost, residual_values.data(),
                                         jacobian_pointers.data()))
        return fail("a residual block could not be evaluated");
      for (std::size_t a = 0; a < parameters.size(); ++a) {
        if (kept_of[a] == -2) continue;
        for (std::size_t b = a; b < parameters.size(); ++b) {
          if (kept_of[b] == -2) continue;
          const Eigen::MatrixXd block = jacobians[a].transpose() * jacobians[b];
          if (kept_of[a] == -1 && kept_of[b] == -1) {
            H_ee += block;
          } else if (kept_of[a] == -1 || kept_of[b] == -1) {
            const bool a_is_e = kept_of[a] == -1;
            const int k = a_is_e ? kept_of[b] : kept_of[a];
            const Eigen::MatrixXd e_k = a_is_e ? block : Eigen::MatrixXd(block.transpose());
            auto [it, inserted] = H_ek.try_emplace(k, e_k);
            if (!inserted) it->second += e_k;
          } else {
            S.Add(kept_of[a], kept_of[b], block);
          }
        }
      }
    }
    if (H_ek.empty()) continue;
    // S -= H_ke H_ee^-1 H_ek over the kept blocks this eliminated block touches.
    const Eigen::LLT<Eigen::MatrixXd> llt(H_ee);
    if (llt.info() != Eigen::Success)
      return fail("an eliminated parameter block is not constrained");
    std::vector<std::pair<int, Eigen::MatrixXd>> solved;  // (k, H_ee^-1 H_ek)
    for (const auto& [k, block] : H_ek) solved.emplace_back(k, llt.solve(block));
    for (std::size_t a = 0; a < solved.size(); ++a) {
      for (std::size_t b = a; b < solved.size(); ++b) {
        const int ka = solved[a].first,
                  kb =
                      solved[b].first;  // The (kb, ka) block is its transpose, which Assemble adds.
        S.Add(ka, kb, -(H_ek.at(ka).transpose() * solved[b].second));
      }
    }
  }

  const Eigen::SparseMatrix<double> S_matrix = S.Assemble(kept, n);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt(
      S_matrix);
  if (ldlt.info() != Eigen::Success)
    return fail("the information matrix is singular (it could not be factored)");
  const Eigen::VectorXd& D = ldlt.vectorD();
  const double largest = D.cwiseAbs().maxCoeff();
  for (int i = 0; i < D.size(); ++i)
    if (!(D[i] > 1e-14 * largest))
      return fail("the information matrix is singular (a parameter is not constrained)");
  const SelectedInverse Z(ldlt.matrixL().nestedExpression(), D);
  const auto& permutation = ldlt.permutationP().indices();  // original index -> factor's
  for (const double* block : wanted) {
    const Kept& k = kept[kept_index.at(block)];
    Eigen::MatrixXd c(k.size, k.size);
    for (int i = 0; i < k.size; ++i)
      for (int j = 0; j < k.size; ++j)
        c(i, j) = Z.At(permutation[k.offset + i], permutation[k.offset + j]);
    covariances->push_back(std::move(c));
  }
  return true;
}

}  // namespace zenith::map
