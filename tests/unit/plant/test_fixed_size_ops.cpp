// The plant's fixed-length N_Vector operations (plant/src/fixed_size_ops.hpp)
// against SUNDIALS' serial implementation: same inputs, same aliasing, the
// coefficients that select each special case; results compared bit for bit.
#include <gtest/gtest.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstring>
#include <random>
#include <vector>

#include "../../../plant/src/fixed_size_ops.hpp"
#include "gpt/plant/model.hpp"

namespace {

constexpr int N = gpt::plant::kStateCount;

struct Ctx {
  SUNContext ctx = nullptr;
  Ctx() { SUNContext_Create(nullptr, &ctx); }
  ~Ctx() { SUNContext_Free(&ctx); }
};

// A pair of vectors with equal contents: `serial` keeps SUNDIALS' operations,
// `fixed` gets the plant's.
struct Pair {
  N_Vector serial, fixed;
  Pair(SUNContext c, std::mt19937_64& rng) : serial(N_VNew_Serial(N, c)), fixed(N_VNew_Serial(N, c)) {
    N_VEnableFusedOps_Serial(serial, SUNTRUE);
    N_VEnableFusedOps_Serial(fixed, SUNTRUE);
    EXPECT_TRUE(gpt::plant::use_fixed_vector_ops(fixed));
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int i = 0; i < N; ++i) NV_Ith_S(serial, i) = NV_Ith_S(fixed, i) = u(rng);
  }
  ~Pair() {
    N_VDestroy(serial);
    N_VDestroy(fixed);
  }
  bool same() const { return std::memcmp(NV_DATA_S(serial), NV_DATA_S(fixed), N * sizeof(double)) == 0; }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

const std::vector<double> kCoefficients = {1.0, -1.0, 0.0, 0.37, -2.5, 1e-7};

}  // namespace

TEST(FixedVectorOps, RefusesAVectorOfAnotherLength) {
  Ctx c;
  N_Vector v = N_VNew_Serial(N + 1, c.ctx);
  auto* before = v->ops->nvlinearsum;
  EXPECT_FALSE(gpt::plant::use_fixed_vector_ops(v));
  EXPECT_EQ(v->ops->nvlinearsum, before);
  N_VDestroy(v);
}

TEST(FixedVectorOps, LinearSumMatchesSerialInEveryCaseAndAliasing) {
  Ctx c;
  std::mt19937_64 rng(7);
  int cases = 0;
  for (double a : kCoefficients)
    for (double b : kCoefficients)
      for (int alias = 0; alias < 3; ++alias) {  // z separate, z == x, z == y
        Pair x(c.ctx, rng), y(c.ctx, rng), z(c.ctx, rng);
        const N_Vector zs = alias == 1 ? x.serial : alias == 2 ? y.serial : z.serial;
        const N_Vector zf = alias == 1 ? x.fixed : alias == 2 ? y.fixed : z.fixed;
        N_VLinearSum(a, x.serial, b, y.serial, zs);
        N_VLinearSum(a, x.fixed, b, y.fixed, zf);
        EXPECT_TRUE(x.same() && y.same() && z.same()) << "a " << a << " b " << b << " alias " << alias;
        ++cases;
      }
  EXPECT_EQ(cases, 108);
}

TEST(FixedVectorOps, ElementwiseAndReductionsMatchSerial) {
  Ctx c;
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    Pair x(c.ctx, rng), y(c.ctx, rng), z(c.ctx, rng), w(c.ctx, rng);
    if (trial % 5 == 0) NV_Ith_S(x.serial, 2) = NV_Ith_S(x.fixed, 2) = 0.0;  // InvTest's zero
    N_VProd(x.serial, y.serial, z.serial), N_VProd(x.fixed, y.fixed, z.fixed);
    EXPECT_TRUE(z.same());
    N_VDiv(x.serial, y.serial, z.serial), N_VDiv(x.fixed, y.fixed, z.fixed);
    EXPECT_TRUE(z.same());
    for (double k : kCoefficients) {
      N_VScale(k, x.serial, z.serial), N_VScale(k, x.fixed, z.fixed);
      EXPECT_TRUE(z.same()) << k;
      N_VScale(k, z.serial, z.serial), N_VScale(k, z.fixed, z.fixed);  // in place
      EXPECT_TRUE(z.same()) << k;
      N_VConst(k, z.serial), N_VConst(k, z.fixed);
      EXPECT_TRUE(z.same());
      N_VAddConst(x.serial, k, z.serial), N_VAddConst(x.fixed, k, z.fixed);
      EXPECT_TRUE(z.same());
      N_VCompare(std::fabs(k), x.serial, z.serial), N_VCompare(std::fabs(k), x.fixed, z.fixed);
      EXPECT_TRUE(z.same());
    }
    N_VAbs(x.serial, z.serial), N_VAbs(x.fixed, z.fixed);
    EXPECT_TRUE(z.same());
    N_VInv(y.serial, z.serial), N_VInv(y.fixed, z.fixed);
    EXPECT_TRUE(z.same());
    EXPECT_EQ(N_VInvTest(x.serial, z.serial), N_VInvTest(x.fixed, z.fixed));
    EXPECT_TRUE(z.same());
    EXPECT_TRUE(same_bits(N_VDotProd(x.serial, y.serial), N_VDotProd(x.fixed, y.fixed)));
    EXPECT_TRUE(same_bits(N_VMaxNorm(x.serial), N_VMaxNorm(x.fixed)));
    EXPECT_TRUE(same_bits(N_VMin(x.serial), N_VMin(x.fixed)));
    EXPECT_TRUE(same_bits(N_VWrmsNorm(x.serial, w.serial), N_VWrmsNorm(x.fixed, w.fixed)));
    EXPECT_TRUE(same_bits(N_VWSqrSumLocal(x.serial, w.serial), N_VWSqrSumLocal(x.fixed, w.fixed)));
  }
}

TEST(FixedVectorOps, FusedOperationsMatchSerial) {
  Ctx c;
  std::mt19937_64 rng(13);
  for (int nvec = 1; nvec <= 6; ++nvec)
    for (int mode = 0; mode < 3; ++mode) {  // z separate; z == X[0] with c[0] == 1; z == X[0] otherwise
      std::vector<Pair*> X;
      for (int k = 0; k < nvec; ++k) X.push_back(new Pair(c.ctx, rng));
      Pair z(c.ctx, rng);
      std::vector<double> coef;
      for (int k = 0; k < nvec; ++k) coef.push_back(kCoefficients[(k + mode) % kCoefficients.size()]);
      if (mode == 1) coef[0] = 1.0;
      if (mode == 2) coef[0] = 0.37;
      std::vector<N_Vector> xs, xf;
      for (Pair* p : X) xs.push_back(p->serial), xf.push_back(p->fixed);
      const N_Vector zs = mode == 0 ? z.serial : xs[0];
      const N_Vector zf = mode == 0 ? z.fixed : xf[0];
      N_VLinearCombination(nvec, coef.data(), xs.data(), zs);
      N_VLinearCombination(nvec, coef.data(), xf.data(), zf);
      bool all = z.same();
      for (Pair* p : X) all = all && p->same();
      EXPECT_TRUE(all) << "linear combination, nvec " << nvec << " mode " << mode;
      // ScaleAddMulti: Z = a x + Y, separate and in place (Y == Z).
      std::vector<Pair*> Y, Z;
      for (int k = 0; k < nvec; ++k) Y.push_back(new Pair(c.ctx, rng)), Z.push_back(new Pair(c.ctx, rng));
      std::vector<N_Vector> ys, yf, zzs, zzf;
      for (int k = 0; k < nvec; ++k)
        ys.push_back(Y[k]->serial), yf.push_back(Y[k]->fixed), zzs.push_back(Z[k]->serial), zzf.push_back(Z[k]->fixed);
      N_VScaleAddMulti(nvec, coef.data(), z.serial, ys.data(), mode == 0 ? zzs.data() : ys.data());
      N_VScaleAddMulti(nvec, coef.data(), z.fixed, yf.data(), mode == 0 ? zzf.data() : yf.data());
      all = true;
      for (int k = 0; k < nvec; ++k) all = all && Y[k]->same() && Z[k]->same();
      EXPECT_TRUE(all) << "scale add multi, nvec " << nvec << " mode " << mode;
      for (Pair* p : X) delete p;
      for (int k = 0; k < nvec; ++k) delete Y[k], delete Z[k];
    }
}

TEST(FixedDenseSolver, FactorAndSolveMatchSunLinSolDense) {
  Ctx c;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  N_Vector y = N_VNew_Serial(N, c.ctx);
  SUNMatrix As = SUNDenseMatrix(N, N, c.ctx), Af = SUNDenseMatrix(N, N, c.ctx);
  SUNLinearSolver Ss = SUNLinSol_Dense(y, As, c.ctx), Sf = SUNLinSol_Dense(y, Af, c.ctx);
  ASSERT_TRUE(gpt::plant::use_fixed_dense_solver(Sf));
  SUNLinSolInitialize(Ss);
  SUNLinSolInitialize(Sf);
  N_Vector bs = N_VNew_Serial(N, c.ctx), bf = N_VNew_Serial(N, c.ctx);
  N_Vector xs = N_VNew_Serial(N, c.ctx), xf = N_VNew_Serial(N, c.ctx);
  int pivoted = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Like CVODE's I - gamma J: a dominant diagonal in most trials, a general
    // matrix (which needs row swaps) in the others, a singular one in one.
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        double v = u(rng);
        if (i == j && trial % 3 != 0) v += 4.0;
        if (trial == 7 && j == 2) v = 0.0;  // a zero column: singular
        SM_ELEMENT_D(As, i, j) = SM_ELEMENT_D(Af, i, j) = v;
      }
    for (int i = 0; i < N; ++i) NV_Ith_S(bs, i) = NV_Ith_S(bf, i) = u(rng);
    const int rs = SUNLinSolSetup(Ss, As), rf = SUNLinSolSetup(Sf, Af);
    EXPECT_EQ(rs, rf) << trial;
    EXPECT_EQ(SUNLinSolLastFlag(Ss), SUNLinSolLastFlag(Sf)) << trial;
    EXPECT_EQ(std::memcmp(SM_DATA_D(As), SM_DATA_D(Af), N * N * sizeof(double)), 0) << "factors, trial " << trial;
    const auto* ps = static_cast<SUNLinearSolverContent_Dense>(Ss->content)->pivots;
    const auto* pf = static_cast<SUNLinearSolverContent_Dense>(Sf->content)->pivots;
    for (int k = 0; k < N; ++k) {
      EXPECT_EQ(ps[k], pf[k]);
      if (rs == 0 && ps[k] != k) ++pivoted;
    }
    if (trial == 7) {
      EXPECT_EQ(rs, SUNLS_LUFACT_FAIL);
      continue;
    }
    ASSERT_EQ(rs, SUNLS_SUCCESS) << trial;
    EXPECT_EQ(SUNLinSolSolve(Ss, As, xs, bs, 0.0), SUNLinSolSolve(Sf, Af, xf, bf, 0.0));
    EXPECT_EQ(std::memcmp(NV_DATA_S(xs), NV_DATA_S(xf), N * sizeof(double)), 0) << "solution, trial " << trial;
    // In place (x == b), as CVODE may call it.
    EXPECT_EQ(SUNLinSolSolve(Ss, As, bs, bs, 0.0), SUNLinSolSolve(Sf, Af, bf, bf, 0.0));
    EXPECT_EQ(std::memcmp(NV_DATA_S(bs), NV_DATA_S(bf), N * sizeof(double)), 0) << "in place, trial " << trial;
  }
  EXPECT_GT(pivoted, 50) << "the trials must exercise row swaps";
  for (N_Vector v : {y, bs, bf, xs, xf}) N_VDestroy(v);
  SUNLinSolFree(Ss);
  SUNLinSolFree(Sf);
  SUNMatDestroy(As);
  SUNMatDestroy(Af);
}

TEST(FixedDenseSolver, RefusesAnotherSize) {
  Ctx c;
  N_Vector y = N_VNew_Serial(N + 1, c.ctx);
  SUNMatrix A = SUNDenseMatrix(N + 1, N + 1, c.ctx);
  SUNLinearSolver S = SUNLinSol_Dense(y, A, c.ctx);
  auto* before = S->ops->solve;
  EXPECT_FALSE(gpt::plant::use_fixed_dense_solver(S));
  EXPECT_EQ(S->ops->solve, before);
  SUNLinSolFree(S);
  SUNMatDestroy(A);
  N_VDestroy(y);
}
