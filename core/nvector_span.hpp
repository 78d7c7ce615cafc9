#pragma once
// SUNDIALS serial N_Vectors seen as std::span (the discretisation sees the state only as spans,
// core/discretisation.hpp), and owners that free SUNDIALS objects. N_VGetArrayPointer is valid
// for serial vectors only (DESIGN.md, Facts: it returns NULL on an N_Vector_Petsc; the PETSc TS
// adapter uses Vec arrays instead).
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <cstddef>
#include <memory>
#include <span>

namespace fctlab::sundials {

/// Reads and writes: a deferred vector (new_deferred_vector) first gives its pending copies
/// (those of which it is the source, and its own) so that the span may be written at once.
inline std::span<double> view(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<std::size_t>(N_VGetLength(v))};
}
/// For a caller that writes every entry and reads none before (a right-hand side's output,
/// Discretisation::rhs): a deferred vector's dependents keep its current values without a
/// copy (the first takes its buffer, v takes that one's, stale, buffer), and a pending copy
/// into v is dropped. The previous contents of the span are unspecified.
std::span<double> overwrite_view(N_Vector v);
const double* read_pointer(N_Vector v);
/// Reads only: a deferred vector whose values are a pending copy takes the copy first, so
/// that the span stays valid whatever the solver copies afterwards.
inline std::span<const double> const_view(N_Vector v) {
  return {read_pointer(v), static_cast<std::size_t>(N_VGetLength(v))};
}

/// Replaces the vector operations of a serial N_Vector that the ARKODE time loops use
/// (linear sums, scalings, copies, norms, the fused linear combination, ...) by
/// implementations compiled with the project's optimisation. Clones inherit them.
/// Why: the packaged SUNDIALS 6.4.1 library is built without optimisation (its
/// N_VLinearCombination_Serial keeps the loop index on the stack; measured with perf,
/// studies/bench/RESULTS.md), so that every vector pass of the solver costs several times a
/// compiled loop. Element-wise operations reproduce SUNDIALS' arithmetic exactly, including
/// its special cases (e.g. N_VLinearSum with a == b computes a (x + y)); sums (dot products,
/// weighted norms) use four partial sums, so they differ from SUNDIALS' sequential sum in
/// round-off only, which is why only the explicit adapter uses them (SundialsIntegrator::
/// fast_vector_ops; the others use use_exact_serial_ops). Call after N_VEnableFusedOps_Serial
/// (which it overrides in part).
void use_fast_serial_ops(N_Vector v);

/// The same compiled operations with every sum taken sequentially from the first entry, in
/// SUNDIALS' own order, so that every result is bitwise that of the packaged operations
/// (tests/test_nvector.cpp compares them op by op and over whole implicit runs): the implicit,
/// IMEX, MRI and CVODE adapters use these, whose Newton-Krylov solves at the edge of
/// convergence must see the packaged round-off. The element-wise operations are 8-38x and the
/// sums about 4x faster than the packaged ones (a sequential sum is bound by the latency of
/// its additions). Call after N_VEnableFusedOps_Serial.
void use_exact_serial_ops(N_Vector v);
/// Whether those adapters install use_exact_serial_ops (default: yes). A process-wide switch
/// for tests and benchmarks that compare them with the packaged operations; it applies from
/// the next Integrator::init.
void set_compiled_exact_ops(bool on);
bool compiled_exact_ops();

/// A serial N_Vector of n entries with the operations of use_fast_serial_ops (fused ones
/// included) whose copies are deferred: N_VScale(1, x, z) between two of them moves no data
/// until x is about to change or z is written or read through a pointer, and a copy onto
/// equal values moves none at all; clones are deferred vectors too. Values, results and
/// rounding are those of eager copies. Why and how: core/nvector_fast.cpp. Free with
/// N_VDestroy.
N_Vector new_deferred_vector(sunindextype n, SUNContext ctx);
bool is_deferred(N_Vector v);
/// Whether the explicit adapter builds its state on deferred vectors (default: yes). A
/// process-wide switch for tests and benchmarks that compare the two (results are bitwise the
/// same); it applies from the next Integrator::init.
void set_deferred_copies(bool on);
bool deferred_copies();

/// Copies of this thread's deferred vectors: recorded without moving data (deferred), not
/// needed at all (skipped: the target held the values already), made (data moved: when a
/// source changed, a pointer was taken, or a copy could not be deferred), and swapped.
struct DeferredCopyCounts {
  long deferred = 0;
  long skipped = 0;
  long made = 0;
  long swapped = 0;  ///< buffers handed to a dependent instead of a copy (overwrite_view)
};
DeferredCopyCounts deferred_copy_counts();

struct ContextFree {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct LinearSolverFree {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct NonlinearSolverFree {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using LinearSolver = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverFree>;
using NonlinearSolver =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverFree>;

}  // namespace fctlab::sundials
