// Marginal covariances of chosen parameter blocks of a solved least-squares problem,
// without the joint covariance: what makes per-landmark uncertainty affordable at site
// scale (thousands of landmarks, tens of thousands of camera poses).
//
// With J the Jacobian at the solution (loss functions and manifolds applied), the
// covariance is (J^T J)^-1. Its blocks for the kept parameters (landmarks, and the
// intrinsics when refined) are the inverse of the Schur complement
//   S = H_kk - H_ke H_ee^-1 H_ek,
// where e are the eliminated blocks (camera poses). Each residual touches at most one
// eliminated block, so H_ee is block diagonal and S is assembled camera by camera; it is
// as sparse as the covisibility of the landmarks. S is factored once (sparse LDL^T, AMD
// ordering) and only the entries of S^-1 on the factor's pattern are computed (Takahashi's
// recurrence, "selected inversion"), which include every diagonal block. Its cost grows
// like the factorisation's, not like the n^2 entries of the full inverse.
//
// The covariance assumes unit residual variance, as Ceres' does: scale it by the
// residuals' variance.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/problem.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace zenith::map {

// `eliminated`: parameter blocks marginalised out first (each residual block of `problem`
// touches at most one). `wanted`: blocks whose marginal covariance is returned, in their
// tangent space, in the same order; every other block that is neither constant nor
// eliminated is kept in S too (it correlates with the wanted ones). Returns false, with
// the reason, when the problem's information is singular (a parameter not constrained) or
// a residual touches two eliminated blocks.
bool MarginalCovariances(const ceres::Problem& problem,
                         const std::vector<const double*>& eliminated,
                         const std::vector<const double*>& wanted,
                         std::vector<Eigen::MatrixXd>* covariances, std::string* why);

}  // namespace zenith::map
