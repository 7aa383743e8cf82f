// fixed_size_ops.hpp — the plant's N_Vector operations and dense linear
// solve at its fixed state length.
//
// CVODE spends its time in vector operations on the 5-entry state (linear
// sums, the weighted RMS norm of the error test, the Nordsieck interpolation
// at every period boundary). SUNDIALS' serial implementation loops over a
// run-time length and reaches each operation through a pointer; at length 5
// the loop set-up costs more than the arithmetic (callgrind: ~190
// instructions per N_VLinearSum, ~460 per interpolation). SUNDIALS lets an
// N_Vector carry its own operations table (sundials_nvector.h), which every
// clone copies, so these replace the hot entries of a serial vector's table
// with loops of compile-time length. Each performs the same floating-point
// operations in the same order as the serial implementation of SUNDIALS
// 6.4.1, including its special cases (a == 1, z == x, ...), so results are
// bit for bit those of the serial vector.
//
// The same holds for the Newton iteration's linear solve: SUNDIALS' dense
// solver factors and solves with loops over run-time sizes (callgrind: ~820
// instructions per 5×5 back substitution); the replacement setup and solve
// perform SUNDlsMat_denseGETRF's and _GETRS's operations in their order.
#pragma once

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nvector.h>

namespace gpt::plant {

/// Replace the hot operations of serial vector `v` (length kStateCount,
/// fused operations enabled) by the fixed-length ones. Returns false, and
/// leaves `v` alone, when its length is not kStateCount.
bool use_fixed_vector_ops(N_Vector v) noexcept;

/// Replace the setup (LU factorisation with partial pivoting) and solve of
/// `s`, made by SUNLinSol_Dense for a kStateCount × kStateCount matrix, by
/// fixed-size ones. Returns false, and leaves `s` alone, for another size.
bool use_fixed_dense_solver(SUNLinearSolver s) noexcept;

}  // namespace gpt::plant
