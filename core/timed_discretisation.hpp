#pragma once
// Where a run's solve time goes (`fctlab run --timers`, summary.json "timers"): a decorator
// that the run loop hands to the integrator in place of the discretisation. It forwards every
// call unchanged (the numbers are bitwise those of an untimed run) and adds the wall time and
// the number of calls of the phases a discretisation owns: the right-hand side (all its forms:
// rhs, rhs_part, rhs_term; the SPH neighbour search runs inside it), the post-step hook (FCT
// and the contact constraint) and the stable-step estimate. The rest of the solve is the
// integrator's own work (stage combinations, Newton and Krylov iterations, copies) and the run
// loop's per-step checks, which the run loop times itself.
// Each timed call reads std::chrono::steady_clock twice (about 0.1 us on the machines of
// studies/bench/notes.md): negligible for runs of 1e4 points and more, a few per cent on a
// few hundred, which is why timing is asked for and not always on (the studies' timed
// repeats run without it).
#include <chrono>
#include <span>
#include <string>
#include <vector>

#include "core/discretisation.hpp"

namespace fctlab {

/// Accumulated wall time (s) and calls of one phase.
struct PhaseTime {
  double seconds = 0;
  long calls = 0;
};

struct PhaseTimes {
  PhaseTime rhs;          ///< right-hand sides (rhs, rhs_part, rhs_term)
  PhaseTime post_step;    ///< post-step hook: FCT, contact
  PhaseTime stable_step;  ///< max_stable_dt, max_stable_dt_nonstiff
};

class TimedDiscretisation final : public Discretisation {
 public:
  explicit TimedDiscretisation(Discretisation& inner) : d_(inner) {}

  const PhaseTimes& times() const { return times_; }

  std::string name() const override { return d_.name(); }
  std::size_t size() const override { return d_.size(); }
  std::vector<FieldRange> fields() const override { return d_.fields(); }
  FieldRange kick_range() const override { return d_.kick_range(); }
  void initial_state(std::span<double> y) const override { d_.initial_state(y); }
  void rhs(double t, std::span<const double> y, std::span<double> dydt) override {
    const Timer timer(times_.rhs);
    d_.rhs(t, y, dydt);
  }
  void rhs_part(double t, std::span<const double> y, std::span<double> dydt, Part part) override {
    const Timer timer(times_.rhs);
    d_.rhs_part(t, y, dydt, part);
  }
  /// A fused update is timed as a right-hand side (its update loop is the rhs's own); one
  /// that declines (false) is not counted, the rhs_part that follows is.
  bool update_part(double t, double dt, std::span<double> y, std::span<double> y_old,
                   std::span<double> scratch, Part part) override {
    const Clock::time_point start = Clock::now();
    if (!d_.update_part(t, dt, y, y_old, scratch, part)) return false;
    times_.rhs.seconds += std::chrono::duration<double>(Clock::now() - start).count();
    ++times_.rhs.calls;
    return true;
  }
  bool update_step(double t, double dt_kick, double dt, std::span<double> y,
                   std::span<double> y_old, std::span<double> scratch) override {
    const Clock::time_point start = Clock::now();
    if (!d_.update_step(t, dt_kick, dt, y, y_old, scratch)) return false;
    times_.rhs.seconds += std::chrono::duration<double>(Clock::now() - start).count();
    times_.rhs.calls += 2;  // the kick and the drift
    return true;
  }
  double max_stable_dt(std::span<const double> y) const override {
    const Timer timer(times_.stable_step);
    return d_.max_stable_dt(y);
  }
  bool has_split() const override { return d_.has_split(); }
  void rhs_term(double t, std::span<const double> y, std::span<double> dydt, Term term) override {
    const Timer timer(times_.rhs);
    d_.rhs_term(t, y, dydt, term);
  }
  double max_stable_dt_nonstiff(std::span<const double> y) const override {
    const Timer timer(times_.stable_step);
    return d_.max_stable_dt_nonstiff(y);
  }
  double time_to_contact(std::span<const double> y) const override {
    return d_.time_to_contact(y);
  }
  void tolerance_scales(std::span<const double> y0, std::span<double> scales) const override {
    d_.tolerance_scales(y0, scales);
  }
  void post_step(double t_new, double dt, std::span<const double> y_old,
                 std::span<double> y_new) override {
    const Timer timer(times_.post_step);
    d_.post_step(t_new, dt, y_old, y_new);
  }
  void check_state(double t, std::span<const double> y) const override { d_.check_state(t, y); }
  bool needs_post_step() const override { return d_.needs_post_step(); }
  std::vector<FieldRange> post_step_reads_old() const override { return d_.post_step_reads_old(); }
  std::vector<ProfilePoint> profile(std::span<const double> y) const override {
    return d_.profile(y);
  }
  Totals totals(std::span<const double> y) const override { return d_.totals(y); }
  std::vector<std::string> components() const override { return d_.components(); }
  double boundary_impulse() const override { return d_.boundary_impulse(); }

 private:
  using Clock = std::chrono::steady_clock;
  /// Adds the wall time of its scope to a phase (also when the call throws).
  class Timer {
   public:
    explicit Timer(PhaseTime& phase) : phase_(phase), start_(Clock::now()) {}
    ~Timer() {
      phase_.seconds += std::chrono::duration<double>(Clock::now() - start_).count();
      ++phase_.calls;
    }
    Timer(const Timer&) = delete;
    Timer& operator=(const Timer&) = delete;

   private:
    PhaseTime& phase_;
    Clock::time_point start_;
  };

  Discretisation& d_;
  mutable PhaseTimes times_;  // the const stable-step queries are timed too
};

}  // namespace fctlab
