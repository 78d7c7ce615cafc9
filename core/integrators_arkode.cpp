// SUNDIALS 6.4 ARKODE adapters (contract: core/integrators_arkode.hpp, core/sundials_integrator.hpp).
// References for the tables: the SUNDIALS 6.4 ARKODE documentation, "Butcher tables" and
// "MRI coupling tables" (each name encodes <method>_<stages>_<embedding order>_<order>),
// with the original papers cited there; Shu & Osher (1988) for SSPRK3; Kennedy & Carpenter
// (2003, 2019) for the ARK*L2SA additive pairs; Knoth & Wolke (1998) and Sandu (2019) for the
// MIS and MRI-GARK couplings.
#include "core/integrators_arkode.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher.h>
#include <arkode/arkode_butcher_dirk.h>
#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>
#include <arkode/arkode_mristep.h>
#include <fmt/format.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "core/errors.hpp"
#include "core/sundials_integrator.hpp"

namespace fctlab {

namespace {

struct TableFree {
  void operator()(ARKodeButcherTable b) const { ARKodeButcherTable_Free(b); }
};
using Table = std::unique_ptr<ARKodeButcherTableMem, TableFree>;
struct CouplingFree {
  void operator()(MRIStepCoupling c) const { MRIStepCoupling_Free(c); }
};
using Coupling = std::unique_ptr<MRIStepCouplingMem, CouplingFree>;

const char* const kSsprk3 = "ssprk3_sundials";

/// Shu & Osher (1988), eq. 2.18, as a Butcher table: c = (0, 1, 1/2),
/// a21 = 1, a31 = a32 = 1/4, b = (1/6, 1/6, 2/3); order 3, no embedding.
Table make_ssprk3_table() {
  double c[3] = {0.0, 1.0, 0.5};
  double A[9] = {0.0, 0.0, 0.0,  //
                 1.0, 0.0, 0.0,  //
                 0.25, 0.25, 0.0};
  double b[3] = {1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0};
  Table t(ARKodeButcherTable_Create(3, 3, 0, c, A, b, nullptr));
  if (!t) throw std::runtime_error("ARKodeButcherTable_Create failed for ssprk3_sundials");
  return t;
}

Table load_erk(const std::string& name) {
  if (name == kSsprk3) return make_ssprk3_table();
  Table t(ARKodeButcherTable_LoadERKByName(name.c_str()));
  if (!t) throw std::runtime_error("ARKodeButcherTable_LoadERKByName failed for " + name);
  return t;
}

Table load_dirk(const std::string& name) {
  Table t(ARKodeButcherTable_LoadDIRKByName(name.c_str()));
  if (!t) throw std::runtime_error("ARKodeButcherTable_LoadDIRKByName failed for " + name);
  return t;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

Table load_any(const std::string& name) {
  return contains(arkode_dirk_table_names(), name) ? load_dirk(name) : load_erk(name);
}

std::string ark_flag(int flag) { return take_flag_name(ARKStepGetReturnFlagName(flag)); }

/// ERKStep: explicit tables (every ERK name, ssprk3_sundials).
class ErkIntegrator final : public SundialsIntegrator {
 public:
  ErkIntegrator(std::string table, double cfl, SolverOptions o, bool workaround)
      : SundialsIntegrator(cfl, o), table_name_(std::move(table)), workaround_(workaround) {
    const Table t = load_erk(table_name_);  // a small malloc, no solver memory
    q_ = t->q;
    p_ = t->p;
    stages_ = t->stages;
  }
  ~ErkIntegrator() override { destroy(); }

  std::string name() const override { return table_name_; }
  IntegratorProperties properties() const override {
    IntegratorProperties p;
    p.order = q_;
    p.stages = stages_;
    p.is_explicit = true;
    // SSP (a convex combination of forward-Euler steps): Shu-Osher SSPRK3 and Heun's
    // method (= SSPRK2), both with SSP coefficient 1.
    p.ssp = table_name_ == kSsprk3 || table_name_ == "ARKODE_HEUN_EULER_2_1_2";
    p.post_step_hook = workaround_;
    p.adaptive = opt_.adaptive;
    return p;
  }
  int embedding_order() const { return p_; }
  /// R(z) = 1 + z b^T Y of the explicit table, Y_i = 1 + z sum_{j<i} a_ij Y_j (the stage
  /// values on y' = lambda y, z = h lambda; Hairer & Wanner II, Sec. IV.2); fixed steps only.
  std::optional<std::complex<double>> stability_function(std::complex<double> z) const override {
    if (opt_.adaptive) return std::nullopt;
    const Table t = load_erk(table_name_);
    std::vector<std::complex<double>> Y(static_cast<std::size_t>(t->stages));
    std::complex<double> r = 1.0;
    for (int i = 0; i < t->stages; ++i) {
      std::complex<double> sum = 0.0;
      for (int j = 0; j < i; ++j) sum += t->A[i][j] * Y[static_cast<std::size_t>(j)];
      Y[static_cast<std::size_t>(i)] = 1.0 + z * sum;
      r += z * t->b[i] * Y[static_cast<std::size_t>(i)];
    }
    return r;
  }

 protected:
  bool fast_vector_ops() const override { return true; }  // no Newton solve (see the base)
  void create(double t0) override {
    if (!workaround_ && d_->needs_post_step())
      throw std::logic_error(table_name_ + ": the stale-RHS workaround is off, so no post-step runs");
    mem_ = ERKStepCreate(rhs_full, t0, y_.get(), ctx_.get());
    if (!mem_) throw std::runtime_error("ERKStepCreate failed");
    check(ERKStepSetUserData(mem_, this), "ERKStepSetUserData");
    check(ERKStepSetErrHandlerFn(mem_, error_handler, this), "ERKStepSetErrHandlerFn");
    const Table t = load_erk(table_name_);
    check(ERKStepSetTable(mem_, t.get()), "ERKStepSetTable");  // ERKStep copies the table
    check(ERKStepSVtolerances(mem_, opt_.rtol, abstol_.get()), "ERKStepSVtolerances");
    if (!opt_.adaptive) {
      // Fixed explicit steps take no error test, but ERKStep still resets the error weights
      // before every step (arkEwtSetSmallReal: N_VConst(SMALL_REAL, ewt), a pass over one
      // vector) and takes N_VWrmsNorm(yn, ewt) for its "too much accuracy" check. A user
      // weight function that fills ewt once saves the pass (measured: 3 % of an
      // ssprk3_sundials step on FD at N = 1e5, studies/bench/RESULTS.md). It fills zeros, not
      // SUNDIALS' SMALL_REAL = DBL_MIN: the check then reads 0 exactly, as it reads about 0
      // with SMALL_REAL, without the subnormal products y_i * DBL_MIN in the norm. (The
      // deferred vectors remember the constant fill, so that norm then reads yn only:
      // core/nvector_fast.cpp, wsqrsum.)
      weights_set_ = nullptr;
      check(ERKStepWFtolerances(mem_, fixed_step_weights), "ERKStepWFtolerances");
      // Fixed steps read no dense output (they land on every output time, see
      // SundialsIntegrator::advance_to): the degree-0 Lagrange interpolant keeps one vector
      // and copies one per step, where the default Hermite keeps and copies two.
      check(ERKStepSetInterpolantType(mem_, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType");
      check(ERKStepSetInterpolantDegree(mem_, 0), "ERKStepSetInterpolantDegree");
    }
    // The post-step hook (FCT) and, with it, the stale-RHS workaround (see the header).
    if (workaround_) check(ERKStepSetPostprocessStepFn(mem_, post_process), "ERKStepSetPostprocessStepFn");
    if (opt_.adaptive) {
      check(ERKStepSetStabilityFn(mem_, stable_step, this), "ERKStepSetStabilityFn");
      check(ERKStepSetMaxNumSteps(mem_, 100000), "ERKStepSetMaxNumSteps");
    }
  }
  void destroy() override {
    if (mem_) ERKStepFree(&mem_);
    mem_ = nullptr;
  }
  void set_fixed_step(double h, std::span<const double>) override {
    check(ERKStepSetFixedStep(mem_, h), "ERKStepSetFixedStep");
  }
  int set_stop_time(double t) override { return ERKStepSetStopTime(mem_, t); }
  int evolve_one_step(double tout, double* tret) override {
    return ERKStepEvolve(mem_, tout, y_.get(), tret, ARK_ONE_STEP);
  }
  void read_stats() override {
    long steps = 0, nfe = 0, netf = 0;
    ERKStepGetNumSteps(mem_, &steps);
    ERKStepGetNumRhsEvals(mem_, &nfe);
    ERKStepGetNumErrTestFails(mem_, &netf);
    stats_.steps = steps;
    stats_.rhs_evals = stats_.rhs_evals_explicit = nfe;
    stats_.rejected_steps = netf;
  }
  std::string flag_name(int flag) const override {
    return take_flag_name(ERKStepGetReturnFlagName(flag));
  }

 private:
  /// ARKEwtFn of fixed steps (see create): zero weights, written on the first call only
  /// (ERKStep passes the same ewt vector every step and writes it nowhere else when the
  /// steps are fixed).
  static int fixed_step_weights(N_Vector, N_Vector ewt, void* self) {
    auto& s = *static_cast<ErkIntegrator*>(self);
    if (s.weights_set_ != ewt) {
      N_VConst(0.0, ewt);
      s.weights_set_ = ewt;
    }
    return 0;
  }

  std::string table_name_;
  N_Vector weights_set_ = nullptr;  ///< the ewt vector that fixed_step_weights has filled
  bool workaround_;
  int q_ = 0, p_ = 0, stages_ = 0;
  void* mem_ = nullptr;
};

/// Newton-Krylov for an ARKStep memory: SUNNonlinSol_Newton + SPGMR without preconditioner,
/// Jv by ARKODE's internal difference quotient (ARKStepSetJacTimes(mem, NULL, NULL)).
struct NewtonKrylov {
  sundials::NonlinearSolver nls;
  sundials::LinearSolver ls;
  void attach(void* mem, N_Vector y, SUNContext ctx, int krylov_dim,
              const std::function<void(int, const char*)>& check) {
    nls.reset(SUNNonlinSol_Newton(y, ctx));
    ls.reset(SUNLinSol_SPGMR(y, SUN_PREC_NONE, krylov_dim, ctx));
    if (!nls || !ls) throw std::runtime_error("SUNNonlinSol_Newton/SUNLinSol_SPGMR failed");
    check(ARKStepSetNonlinearSolver(mem, nls.get()), "ARKStepSetNonlinearSolver");
    check(ARKStepSetLinearSolver(mem, ls.get(), nullptr), "ARKStepSetLinearSolver");
    check(ARKStepSetJacTimes(mem, nullptr, nullptr), "ARKStepSetJacTimes");
  }
  /// Fixed steps cannot be shortened after a convergence failure (it is fatal there), so
  /// Newton gets 10 iterations instead of SUNDIALS' 3; adaptive steps keep the default.
  static void newton_iterations(void* mem, bool adaptive,
                                const std::function<void(int, const char*)>& check) {
    if (!adaptive) check(ARKStepSetMaxNonlinIters(mem, 10), "ARKStepSetMaxNonlinIters");
  }
};

/// ARKStep: a DIRK table with f implicit, or an additive IMEX pair (nonstiff explicit, stiff
/// implicit).
class ArkIntegrator final : public SundialsIntegrator {
 public:
  /// imex: `explicit_table` and `implicit_table` form the pair; else implicit_table alone.
  ArkIntegrator(std::string name, std::string explicit_table, std::string implicit_table,
                double cfl, SolverOptions o)
      : SundialsIntegrator(cfl, o), name_(std::move(name)), explicit_(std::move(explicit_table)),
        implicit_(std::move(implicit_table)) {
    const Table bi = load_dirk(implicit_);
    q_ = bi->q;
    p_ = bi->p;
    stages_ = bi->stages;
    if (imex()) {
      const Table be = load_erk(explicit_);
      q_ = std::min(q_, be->q);
      p_ = std::min(p_, be->p);
    }
  }
  ~ArkIntegrator() override { destroy(); }

  bool imex() const { return !explicit_.empty(); }
  std::string name() const override { return name_; }
  IntegratorProperties properties() const override {
    IntegratorProperties p;
    p.order = q_;
    p.stages = stages_;
    p.is_explicit = false;
    p.ssp = false;
    p.post_step_hook = true;
    p.adaptive = opt_.adaptive;
    return p;
  }
  int embedding_order() const { return p_; }

 protected:
  bool step_from_nonstiff() const override { return true; }
  void create(double t0) override {
    mem_ = imex() ? ARKStepCreate(rhs_nonstiff, rhs_stiff, t0, y_.get(), ctx_.get())
                  : ARKStepCreate(nullptr, rhs_full, t0, y_.get(), ctx_.get());
    if (!mem_) throw std::runtime_error("ARKStepCreate failed");
    check(ARKStepSetUserData(mem_, this), "ARKStepSetUserData");
    check(ARKStepSetErrHandlerFn(mem_, error_handler, this), "ARKStepSetErrHandlerFn");
    const Table bi = load_dirk(implicit_);
    if (imex()) {
      const Table be = load_erk(explicit_);
      check(ARKStepSetTables(mem_, q_, p_, bi.get(), be.get()), "ARKStepSetTables");
    } else {
      check(ARKStepSetTables(mem_, q_, p_, bi.get(), nullptr), "ARKStepSetTables");
    }
    check(ARKStepSVtolerances(mem_, opt_.rtol, abstol_.get()), "ARKStepSVtolerances");
    const auto chk = [this](int f, const char* c) { check(f, c); };
    nk_.attach(mem_, y_.get(), ctx_.get(), opt_.krylov_dim, chk);
    NewtonKrylov::newton_iterations(mem_, opt_.adaptive, chk);
    check(ARKStepSetPostprocessStepFn(mem_, post_process), "ARKStepSetPostprocessStepFn");
    if (opt_.adaptive) {
      if (imex()) check(ARKStepSetStabilityFn(mem_, stable_step_nonstiff, this), "ARKStepSetStabilityFn");
      check(ARKStepSetMaxNumSteps(mem_, 100000), "ARKStepSetMaxNumSteps");
    }
  }
  void destroy() override {
    if (mem_) ARKStepFree(&mem_);
    mem_ = nullptr;
    nk_ = {};
  }
  void set_fixed_step(double h, std::span<const double>) override {
    check(ARKStepSetFixedStep(mem_, h), "ARKStepSetFixedStep");
  }
  int set_stop_time(double t) override { return ARKStepSetStopTime(mem_, t); }
  int evolve_one_step(double tout, double* tret) override {
    return ARKStepEvolve(mem_, tout, y_.get(), tret, ARK_ONE_STEP);
  }
  void read_stats() override {
    long steps = 0, nfe = 0, nfi = 0, netf = 0, nsf = 0, nni = 0, nli = 0, nfels = 0;
    ARKStepGetNumSteps(mem_, &steps);
    ARKStepGetNumRhsEvals(mem_, &nfe, &nfi);
    ARKStepGetNumErrTestFails(mem_, &netf);
    ARKStepGetNumStepSolveFails(mem_, &nsf);
    ARKStepGetNumNonlinSolvIters(mem_, &nni);
    ARKStepGetNumLinIters(mem_, &nli);
    ARKStepGetNumLinRhsEvals(mem_, &nfels);  // f_i evaluations of the Jv difference quotients
    stats_.steps = steps;
    stats_.rhs_evals_explicit = nfe;
    stats_.rhs_evals_implicit = nfi + nfels;
    stats_.rhs_evals = nfe + nfi + nfels;
    stats_.rejected_steps = netf + nsf;
    stats_.nonlinear_iterations = nni;
    stats_.linear_iterations = nli;
  }
  std::string flag_name(int flag) const override { return ark_flag(flag); }

 private:
  std::string name_, explicit_, implicit_;
  int q_ = 0, p_ = 0, stages_ = 0;
  void* mem_ = nullptr;
  NewtonKrylov nk_;
};

/// MRIStep: slow = nonstiff term with an explicit MRI coupling table, fast = stiff term with
/// an inner ARKStep (ERK table: explicit; DIRK table: Newton-Krylov). Slow step
/// H = cfl * max_stable_dt_nonstiff; fast step H / m with m = ceil(H / (cfl * max_stable_dt)).
class MriIntegrator final : public SundialsIntegrator {
 public:
  MriIntegrator(std::string slow, std::string fast, double cfl, SolverOptions o)
      : SundialsIntegrator(cfl, o), slow_(std::move(slow)), fast_(std::move(fast)) {
    const Coupling c(MRIStepCoupling_LoadTableByName(slow_.c_str()));
    if (!c) throw std::runtime_error("MRIStepCoupling_LoadTableByName failed for " + slow_);
    const Table f = load_any(fast_);
    q_ = std::min(c->q, f->q);
    stages_ = c->stages;
    fast_implicit_ = contains(arkode_dirk_table_names(), fast_);
  }
  ~MriIntegrator() override { destroy(); }

  std::string name() const override { return "mri"; }
  IntegratorProperties properties() const override {
    IntegratorProperties p;
    p.order = q_;
    p.stages = stages_;
    p.is_explicit = !fast_implicit_;
    p.ssp = false;
    p.post_step_hook = true;
    p.adaptive = false;
    return p;
  }

 protected:
  bool step_from_nonstiff() const override { return true; }
  void create(double t0) override {
    inner_ = fast_implicit_ ? ARKStepCreate(nullptr, rhs_stiff, t0, y_.get(), ctx_.get())
                            : ARKStepCreate(rhs_stiff, nullptr, t0, y_.get(), ctx_.get());
    if (!inner_) throw std::runtime_error("ARKStepCreate (fast) failed");
    check(ARKStepSetUserData(inner_, this), "ARKStepSetUserData");
    check(ARKStepSetErrHandlerFn(inner_, error_handler, this), "ARKStepSetErrHandlerFn");
    {
      const Table f = load_any(fast_);
      if (fast_implicit_) {
        check(ARKStepSetTables(inner_, f->q, f->p, f.get(), nullptr), "ARKStepSetTables");
      } else {
        check(ARKStepSetTables(inner_, f->q, f->p, nullptr, f.get()), "ARKStepSetTables");
      }
    }
    check(ARKStepSVtolerances(inner_, opt_.rtol, abstol_.get()), "ARKStepSVtolerances");
    if (fast_implicit_) {
      const auto chk = [this](int f, const char* c) { check(f, c); };
      nk_.attach(inner_, y_.get(), ctx_.get(), opt_.krylov_dim, chk);
      NewtonKrylov::newton_iterations(inner_, false, chk);
    }
    check(ARKStepSetMaxNumSteps(inner_, 1000000), "ARKStepSetMaxNumSteps");
    check(ARKStepCreateMRIStepInnerStepper(inner_, &stepper_), "ARKStepCreateMRIStepInnerStepper");
    mem_ = MRIStepCreate(rhs_nonstiff, nullptr, t0, y_.get(), stepper_, ctx_.get());
    if (!mem_) throw std::runtime_error("MRIStepCreate failed");
    check(MRIStepSetUserData(mem_, this), "MRIStepSetUserData");
    check(MRIStepSetErrHandlerFn(mem_, error_handler, this), "MRIStepSetErrHandlerFn");
    const Coupling c(MRIStepCoupling_LoadTableByName(slow_.c_str()));
    check(MRIStepSetCoupling(mem_, c.get()), "MRIStepSetCoupling");
    check(MRIStepSVtolerances(mem_, opt_.rtol, abstol_.get()), "MRIStepSVtolerances");
    check(MRIStepSetPostprocessStepFn(mem_, post_process), "MRIStepSetPostprocessStepFn");
  }
  void destroy() override {
    if (mem_) MRIStepFree(&mem_);
    if (stepper_) MRIStepInnerStepper_Free(&stepper_);
    if (inner_) ARKStepFree(&inner_);
    mem_ = inner_ = nullptr;
    stepper_ = nullptr;
    nk_ = {};
  }
  void set_fixed_step(double h, std::span<const double> y) override {
    check(MRIStepSetFixedStep(mem_, h), "MRIStepSetFixedStep");
    const double fast_stable = cfl_ * d_->max_stable_dt(y);
    const double m = std::max(1.0, std::ceil(h / fast_stable * (1 - 1e-12)));
    substeps_ = static_cast<long>(m);
    check(ARKStepSetFixedStep(inner_, h / m), "ARKStepSetFixedStep (fast)");
  }
  /// MRIStep 6.4 does not hand a post-processed slow state to its inner stepper, which
  /// would start the next step's fast stages from the uncorrected V~ (measured: the
  /// correction is lost). Resetting the inner ARKStep to the corrected state fixes it.
  void after_post_step(double t, N_Vector y) override {
    check(ARKStepReset(inner_, t, y), "ARKStepReset (fast)");
  }
  int set_stop_time(double t) override { return MRIStepSetStopTime(mem_, t); }
  int evolve_one_step(double tout, double* tret) override {
    return MRIStepEvolve(mem_, tout, y_.get(), tret, ARK_ONE_STEP);
  }
  void read_stats() override {
    long steps = 0, nfse = 0, nfsi = 0, nfe = 0, nfi = 0, nni = 0, nli = 0, nfels = 0, nsf = 0;
    MRIStepGetNumSteps(mem_, &steps);
    MRIStepGetNumRhsEvals(mem_, &nfse, &nfsi);
    ARKStepGetNumRhsEvals(inner_, &nfe, &nfi);
    if (fast_implicit_) {
      ARKStepGetNumNonlinSolvIters(inner_, &nni);
      ARKStepGetNumLinIters(inner_, &nli);
      ARKStepGetNumLinRhsEvals(inner_, &nfels);
      ARKStepGetNumStepSolveFails(inner_, &nsf);
    }
    stats_.steps = steps;
    stats_.rhs_evals_explicit = nfse + nfsi;            // slow term
    stats_.rhs_evals_implicit = nfe + nfi + nfels;      // fast term
    stats_.rhs_evals = stats_.rhs_evals_explicit + stats_.rhs_evals_implicit;
    stats_.rejected_steps = nsf;
    stats_.nonlinear_iterations = nni;
    stats_.linear_iterations = nli;
  }
  std::string flag_name(int flag) const override {
    return take_flag_name(MRIStepGetReturnFlagName(flag));
  }

 private:
  std::string slow_, fast_;
  bool fast_implicit_ = false;
  int q_ = 0, stages_ = 0;
  long substeps_ = 1;
  void* mem_ = nullptr;
  void* inner_ = nullptr;
  MRIStepInnerStepper stepper_ = nullptr;
  NewtonKrylov nk_;
};

std::string join(const std::vector<std::string>& v) { return fmt::format("{}", fmt::join(v, ", ")); }

/// The additive pairs of SUNDIALS 6.4 (same abscissae and weights, Kennedy & Carpenter).
const std::vector<std::pair<std::string, std::string>>& imex_pairs() {
  static const std::vector<std::pair<std::string, std::string>> p = {
      {"ARKODE_ARK324L2SA_ERK_4_2_3", "ARKODE_ARK324L2SA_DIRK_4_2_3"},
      {"ARKODE_ARK436L2SA_ERK_6_3_4", "ARKODE_ARK436L2SA_DIRK_6_3_4"},
      {"ARKODE_ARK437L2SA_ERK_7_3_4", "ARKODE_ARK437L2SA_DIRK_7_3_4"},
      {"ARKODE_ARK548L2SA_ERK_8_4_5", "ARKODE_ARK548L2SA_DIRK_8_4_5"},
      {"ARKODE_ARK548L2SAb_ERK_8_4_5", "ARKODE_ARK548L2SAb_DIRK_8_4_5"},
  };
  return p;
}

/// Refuses adaptive steps for a table without an embedding.
void require_embedding(Params& block, const std::string& table, int p, const SolverOptions& o) {
  if (o.adaptive && p <= 0) {
    block.fail("adaptive", fmt::format("table {} has no embedded method, so it cannot adapt its "
                                       "step; use adaptive: false (fixed step from cfl)",
                                       table));
  }
}

}  // namespace

const std::vector<std::string>& arkode_erk_table_names() {
  static const std::vector<std::string> n = {
      "ARKODE_HEUN_EULER_2_1_2",     "ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_ARK324L2SA_ERK_4_2_3",
      "ARKODE_ZONNEVELD_5_3_4",      "ARKODE_ARK436L2SA_ERK_6_3_4",   "ARKODE_SAYFY_ABURUB_6_3_4",
      "ARKODE_CASH_KARP_6_4_5",      "ARKODE_FEHLBERG_6_4_5",         "ARKODE_DORMAND_PRINCE_7_4_5",
      "ARKODE_ARK548L2SA_ERK_8_4_5", "ARKODE_VERNER_8_5_6",           "ARKODE_FEHLBERG_13_7_8",
      "ARKODE_KNOTH_WOLKE_3_3",      "ARKODE_ARK437L2SA_ERK_7_3_4",   "ARKODE_ARK548L2SAb_ERK_8_4_5",
  };
  return n;
}

const std::vector<std::string>& arkode_dirk_table_names() {
  static const std::vector<std::string> n = {
      "ARKODE_SDIRK_2_1_2",          "ARKODE_BILLINGTON_3_3_2",      "ARKODE_TRBDF2_3_3_2",
      "ARKODE_KVAERNO_4_2_3",        "ARKODE_ARK324L2SA_DIRK_4_2_3", "ARKODE_CASH_5_2_4",
      "ARKODE_CASH_5_3_4",           "ARKODE_SDIRK_5_3_4",           "ARKODE_KVAERNO_5_3_4",
      "ARKODE_ARK436L2SA_DIRK_6_3_4", "ARKODE_KVAERNO_7_4_5",        "ARKODE_ARK548L2SA_DIRK_8_4_5",
      "ARKODE_ARK437L2SA_DIRK_7_3_4", "ARKODE_ARK548L2SAb_DIRK_8_4_5", "ARKODE_ESDIRK324L2SA_4_2_3",
      "ARKODE_ESDIRK325L2SA_5_2_3",  "ARKODE_ESDIRK32I5L2SA_5_2_3",  "ARKODE_ESDIRK436L2SA_6_3_4",
      "ARKODE_ESDIRK43I6L2SA_6_3_4", "ARKODE_QESDIRK436L2SA_6_3_4",  "ARKODE_ESDIRK437L2SA_7_3_4",
      "ARKODE_ESDIRK547L2SA_7_4_5",  "ARKODE_ESDIRK547L2SA2_7_4_5",
  };
  return n;
}

const std::vector<std::string>& arkode_mri_slow_table_names() {
  // The explicit couplings of SUNDIALS 6.4 (the slow term is the nonstiff one).
  static const std::vector<std::string> n = {"ARKODE_MIS_KW3", "ARKODE_MRI_GARK_ERK33a",
                                             "ARKODE_MRI_GARK_ERK45a"};
  return n;
}

std::unique_ptr<Integrator> make_arkode_erk(const std::string& table, double cfl,
                                            const SolverOptions& options, bool stale_rhs_workaround) {
  return std::make_unique<ErkIntegrator>(table, cfl, options, stale_rhs_workaround);
}

void register_arkode_integrators(Registry<IntegratorFactory>& r) {
  std::vector<std::string> erk = arkode_erk_table_names();
  erk.push_back(kSsprk3);
  for (const auto& t : erk) {
    const bool ssp = t == kSsprk3;
    r.add(t,
          ssp ? "SUNDIALS ERKStep, Shu-Osher SSPRK3 built with ARKodeButcherTable_Create (no embedding)"
              : "SUNDIALS ERKStep, ERK table " + t + " (<name>_<stages>_<embedding>_<order>)",
          [t](Params& block, double cfl) -> std::unique_ptr<Integrator> {
            const SolverOptions o = read_solver_options(block, false);
            auto integ = std::make_unique<ErkIntegrator>(t, cfl, o, true);
            require_embedding(block, t, integ->embedding_order(), o);
            return integ;
          });
  }
  for (const auto& t : arkode_dirk_table_names()) {
    r.add(t, "SUNDIALS ARKStep, DIRK table " + t + ", Newton-Krylov (Jacobian-free GMRES)",
          [t](Params& block, double cfl) -> std::unique_ptr<Integrator> {
            const SolverOptions o = read_solver_options(block, true);
            auto integ = std::make_unique<ArkIntegrator>(t, "", t, cfl, o);
            require_embedding(block, t, integ->embedding_order(), o);
            return integ;
          });
  }
  r.add("ark_imex",
        "SUNDIALS ARKStep IMEX: elastic terms explicit, artificial viscosity implicit "
        "(explicit:/implicit: tables of one ARK pair; Newton-Krylov)",
        [](Params& block, double cfl) -> std::unique_ptr<Integrator> {
          std::vector<std::string> ex, im;
          for (const auto& [e, i] : imex_pairs()) {
            ex.push_back(e);
            im.push_back(i);
          }
          const std::string e = block.get_choice("explicit", ex.front(), ex,
                                                 "explicit table of the additive pair (nonstiff term)");
          const std::string i = block.get_choice("implicit", im.front(), im,
                                                 "implicit table of the additive pair (stiff term)");
          const auto pos = std::find(ex.begin(), ex.end(), e) - ex.begin();
          if (im[static_cast<std::size_t>(pos)] != i) {
            std::vector<std::string> pairs;
            for (const auto& [pe, pi] : imex_pairs()) pairs.push_back(pe + " + " + pi);
            block.fail("implicit", fmt::format("{} and {} are not one additive pair; the pairs are: {}",
                                               e, i, join(pairs)));
          }
          const SolverOptions o = read_solver_options(block, true);
          auto integ = std::make_unique<ArkIntegrator>("ark_imex", e, i, cfl, o);
          require_embedding(block, i, integ->embedding_order(), o);
          return integ;
        });
  r.add("mri",
        "SUNDIALS MRIStep multirate: slow: MRI coupling (elastic terms), fast: ERK or DIRK "
        "table (artificial viscosity / stiffest term), fixed slow step",
        [](Params& block, double cfl) -> std::unique_ptr<Integrator> {
          const std::string slow =
              block.get_choice("slow", "ARKODE_MIS_KW3", arkode_mri_slow_table_names(),
                               "MRI coupling table of the slow (nonstiff) term");
          std::vector<std::string> fast_names = arkode_erk_table_names();
          for (const auto& t : arkode_dirk_table_names()) fast_names.push_back(t);
          const std::string fast =
              block.get_choice("fast", "ARKODE_KNOTH_WOLKE_3_3", fast_names,
                               "ERK or DIRK table of the fast (stiff) term's inner ARKStep");
          const SolverOptions o = read_solver_options(block, contains(arkode_dirk_table_names(), fast));
          if (o.adaptive)
            block.fail("adaptive", "MRIStep in SUNDIALS 6.4 takes fixed slow steps only: use "
                                   "adaptive: false (slow step cfl * elastic stable step)");
          return std::make_unique<MriIntegrator>(slow, fast, cfl, o);
        });
}

}  // namespace fctlab
