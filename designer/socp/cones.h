// Cone arithmetic for K = R_+^l x Q^{q_1} x ... x Q^{q_J} (designer/socp/problem.h layout):
// Nesterov-Todd scaling in arithmetic (O(cone dimension)) form, Jordan product/division, step to the
// boundary, identity element. Formulas follow CVXOPT (coneprog.pdf, sec. 4) and ECOS (Domahidi et al. 2013).
//
// NT scaling of a SOC block with s, z in int Q:  W = eta * Wbar,
//   Wbar = [ a   q'              ]      wbar = (a, q),  wbar' J wbar = 1,  J = diag(1, -I)
//          [ q   I + q q'/(1 + a)]
//   W z = W^{-1} s = lambda, Wbar^{-1} = J Wbar J, W^2 = eta^2 (2 wbar wbar' - J).
// Orthant rows: W = diag(sqrt(s_i / z_i)).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "designer/socp/huge_alloc.h"

namespace scantwin::socp {

struct ConeLayout {
  int num_nonneg = 0;             // l
  std::vector<int> soc_dims;      // q_j
  std::vector<int> soc_offsets;   // first row of cone j (>= l)
  int num_rows = 0;               // m

  ConeLayout() = default;
  ConeLayout(int l, std::vector<int> dims);
  int num_soc() const { return static_cast<int>(soc_dims.size()); }
  // Barrier degree nu = l + J (the identity e has e'e = nu).
  int degree() const { return num_nonneg + num_soc(); }
};

// Work vectors owned by the solver may live in its huge-page arena (Eigen::Map): the functions the
// iteration calls on them take Eigen::Ref (a const VectorXd& would silently copy a Map into a temporary).
using VecIn = Eigen::Ref<const Eigen::VectorXd>;
using VecOut = Eigen::Ref<Eigen::VectorXd>;

struct NtScaling {
  using Vec = Eigen::Map<Eigen::VectorXd>;
  Eigen::VectorXd orth_w;     // l: sqrt(s/z)
  // The O(m) parts live in one huge-page block (huge_alloc.h), sized by resize() (set_identity_scaling
  // and compute_nt_scaling call it); they are maps into it, so NtScaling is neither copied nor moved.
  Vec eta{nullptr, 0};        // J
  Vec inv_eta{nullptr, 0};    // 1 / eta (precomputed: the apply functions are the hot loop)
  Vec inv_1pa{nullptr, 0};    // 1 / (1 + a)
  Vec wbar{nullptr, 0};       // m - l: (a, q) per SOC block, stored at block rows - l
  Vec lambda{nullptr, 0};     // m: W z = W^{-1} s

  NtScaling() = default;
  NtScaling(const NtScaling&) = delete;
  NtScaling& operator=(const NtScaling&) = delete;
  // Sizes the parts for K (no-op if already sized for K's shape); contents unspecified after a change.
  void resize(const ConeLayout& K);

 private:
  std::vector<double, HugePageAllocator<double>> store_;
  int l_ = -1, m_ = -1, soc_ = -1;
};

// Sets the scaling to W = I (used for the initial point), lambda unspecified.
void set_identity_scaling(const ConeLayout& K, NtScaling& W);
// Computes W and lambda; returns false if s or z is not strictly inside K (no scaling exists).
bool compute_nt_scaling(const ConeLayout& K, const VecIn& s, const VecIn& z, NtScaling& W);
// The same, and the predictor's Newton right-hand side, z block, in the same pass: rc = -lambda o lambda,
// so u = lambda \ rc = -lambda exactly (finish_direction takes it as u = null) and qz = -rz - W u =
// W lambda - rz (qz unspecified when it returns false).
bool compute_nt_scaling_and_affine_rhs(const ConeLayout& K, const VecIn& s, const VecIn& z, const VecIn& rz,
                                       NtScaling& W, VecOut qz);
// The same in pieces, for a pass that produces s, z and rz chunk by chunk (step_residuals_and_scaling):
// prepare_nt_scaling once, then nt_scaling_chunk for the orthant rows (orthant = true) and for cones
// [j0, j1), covering every row once, in any order; each row gets the whole pass's values. qz (and rz)
// may be null (compute_nt_scaling). Returns false if a row is not strictly inside K or lambda is not
// finite there (the chunk's W, lambda, qz unspecified then).
void prepare_nt_scaling(const ConeLayout& K, NtScaling& W);
bool nt_scaling_chunk(const ConeLayout& K, const double* s, const double* z, NtScaling& W, const double* rz,
                      double* qz, int j0, int j1, bool orthant);

// out = W u, W^{-1} u, W^2 u, W^{-2} u (out may not alias u).
void apply_w(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out);
void apply_winv(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out);
void apply_w2(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out);
void apply_winv2(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out);

// Fused per-cone kernels of the iteration (one pass over the cone data instead of several; the
// arithmetic per element is the same as the composition of the functions above).
// gdx_res holds G dx on entry and rz - (G dx - W^2 dz) on exit (the z block of the unreduced KKT
// residual, kkt.h); returns its inf-norm (+inf if not finite).
double kkt_z_residual(const ConeLayout& K, const NtScaling& W, const VecIn& dz, const VecIn& rz, VecOut gdx_res);
// Newton right-hand side, z block, of the corrector: rc = -lambda o lambda - a o b + sm e (a = W^{-1} ds_aff, b = W dz_aff, sm = sigma mu),
// u = lambda \ rc, qz = -factor * rz - W u (one pass; same arithmetic as jordan_product/jordan_division).
// Each cone's a and b are read before its u is written: u may share storage with a or b.
void corrector_rhs_z(const ConeLayout& K, const NtScaling& W, const VecIn& a, const VecIn& b, double sm,
                     const VecIn& rz, double factor, VecOut u, VecOut qz);
// A search direction from the two Newton solves, in one pass: dz = z2 + dtau z1, dzs = W dz,
// dss = u - dzs, ds = W dss (not formed if ds is null); dz, dzs, dss (and ds) must have m entries. Returns min(cap, the largest t >= 0 with
// lambda + t dss and lambda + t dzs both in K), cap > 0; cones for which lambda + cap d is strictly
// inside are not searched for boundary crossings (convexity), so a small cap saves most of the work.
// u = null stands for u = -lambda (the predictor's; the same arithmetic as passing -lambda). dz is stored
// only if store_dz, dzs and dss only if store_lambda_space (their contents are unspecified otherwise): the
// predictor needs only dzs, dss (for the corrector), the corrector only dz and ds (for the step).
// Each cone's inputs are read before its outputs are written, so z2, dz and dzs may share storage, and
// so may u, dss and ds.
double finish_direction(const ConeLayout& K, const NtScaling& W, const VecIn& z2, const VecIn& z1, double dtau,
                        const double* u, VecOut dz, VecOut dzs, VecOut dss, double* ds, double cap,
                        bool store_dz = true, bool store_lambda_space = true);

// Jordan product u o v: orthant elementwise, SOC (u'v, u0 v1 + v0 u1).
void jordan_product(const ConeLayout& K, const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& out);
// Jordan division: out solves lambda o out = r (lambda strictly inside K).
void jordan_division(const ConeLayout& K, const Eigen::VectorXd& lambda, const Eigen::VectorXd& r, Eigen::VectorXd& out);
// u += alpha * e.
void add_identity(const ConeLayout& K, double alpha, VecOut u);
// e'u: the sum of the orthant entries and the second-order cones' heads u0.
double identity_dot(const ConeLayout& K, const VecIn& u);
// min over blocks of (u_i) for orthant rows and (u0 - ||u1||) for SOC blocks ("smallest eigenvalue").
double min_cone_margin(const ConeLayout& K, const VecIn& u);
// Largest alpha in [0, inf) with u + alpha d in K, u strictly inside K (returns +inf if unbounded).
double max_step(const ConeLayout& K, const Eigen::VectorXd& u, const Eigen::VectorXd& d);
// Largest t >= 0 keeping (u0 + t d0, u1 + t d1) in Q; used by max_step (exposed for tests).
double soc_max_step(const double* u, const double* d, int q);

}  // namespace scantwin::socp
