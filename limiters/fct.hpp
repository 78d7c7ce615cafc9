#pragma once
// The shared Flux-Corrected Transport module (DESIGN.md, "FCT step"; paper eqs. 5-11).
// Pure algebraic kernels on plain arrays: a solver hands in the values of one field along a
// chain (FD nodes or cells, SPH particles sorted by reference position) or a list of
// interacting pairs, never a mesh or a particle object. Depends on the standard library only.
//
// Sign convention (chains). Interface k sits between chain entries k and k+1 ("k+1/2").
// Every flux of interface k is formed as  coefficient * (W_{k+1} - W_k), so it is positive when
// the field rises from k to k+1:
//   diffusion      F_k = eta1 (V^n_{k+1} - V^n_k)         is ADDED to V_k and subtracted from
//                  V_{k+1} (paper eq. 7: V-bar_i = V~_i + F_i - F_{i-1}); it moves the
//                  quantity from k+1 to k, down the gradient;
//   antidiffusion  F_k = eta2 (V~_{k+1} - V~_k)           is SUBTRACTED from V_k and added to
//                  V_{k+1} (paper eq. 10: V_i = V-bar_i - F^c_i + F^c_{i-1}); it moves the
//                  quantity from k to k+1, up the gradient.
// S = sign(F_k) is the sign of the raw antidiffusive flux (paper eq. 9; LCPFCT's sign(Delta_k)
// with FctOptions::sign_from_diffused), and Delta_k = V-bar_{k+1} - V-bar_k the diffused
// difference across interface k.
//
// Masses. With lumped masses m_i (FD boundary half-cells, nodes between two materials, SPH
// bodies of different density) the fluxes act on m_i V_i (Zalesak 1979; Kuzmin), so that
// sum_i m_i V_i is unchanged:
//   * every flux of interface k carries the interface mass  m_{k+1/2} = min(m_k, m_{k+1}),
//     F_k = eta m_{k+1/2} (W_{k+1} - W_k), and V_i changes by (F_i - F_{i-1}) / m_i. The min
//     keeps the effective coefficient seen by either neighbour, eta m_{k+1/2} / m_i, at or
//     below eta, so a coefficient that is stable for equal masses stays stable;
//   * the Boris-Book limiters weigh each Delta with the mass of the entry it protects, as
//     LCPFCT does with its cell volumes (TERM/TERP = LN * DIFF): Delta_{k-1}, Delta_{k-2} with
//     m_k (the entry that loses), Delta_{k+1}, Delta_{k+2} with m_{k+1} (the entry that gains),
//     and Delta_k itself (eq. 11 only) with m_{k+1/2};
//   * with no masses (empty span) every mass is exactly 1 and the code performs exactly the
//     paper's arithmetic; equal non-unit masses give the same result to round-off.
//
// Chain ends are closed: no flux crosses them (call once per independent segment); the
// interfaces are 0 .. n-2. Near the ends the limiters ask for Deltas that do not exist:
//   * eq. 9's terms S Delta_{k-1}, S Delta_{k+1} (in both Boris-Book limiters) count a missing
//     Delta as 0, as if the end were a mirror (LCPFCT's reflecting guard cell, SRHO = 1,
//     VRHO = 0, gives DIFF = 0 there). This forbids antidiffusion across the first and the
//     last interface, and it is what keeps an end value from becoming a new extremum: the
//     end entry has only one flux, and nothing else bounds it;
//   * eq. 11's extra terms S Delta_{k-2}, S Delta_{k+2} are left out of the min where they
//     fall outside the chain; they are not needed for the bound, so the widened limiter
//     forbids no more interfaces than eq. 9 does.
// The price of the default: the end interface is diffused by eta1 every call and never
// antidiffused, so a closed end pulls its end difference towards 0 (a zero-gradient, Neumann-
// like condition): a linear ramp reaching a closed end is rounded at its last two entries.
// LCPFCT with its zero-slope guard cells behaves the same way. FctOptions::open_ends chooses
// the other rule.
// Zalesak's limiter needs no such rule: its bounds come from each entry's own neighbours.
// fct_correct_periodic treats the chain as a ring instead (entry n-1 neighbours entry 0).
//
// Contracts (tested in tests/test_fct.cpp):
//   1. sum_i m_i V_i after == sum_i m_i V~_i before, to round-off (antisymmetric fluxes), for
//      every limiter, coefficient set and form;
//   2. no new extrema: V^{n+1}_i lies within [min, max] of the diffused field over i-1 .. i+1
//      (within round-off) for the widened and Zalesak limiters always, and for boris_book
//      (eq. 9) when `prelimit` or `sign_from_diffused` is on or the form is explicit (then
//      S Delta_k >= 0 at every active interface, and two fluxes into one entry cannot both
//      push it the same way past a neighbour); with open_ends, except the two end entries.
//      Eq. 9 as printed checks neither the sign of Delta_i nor the sum of the two fluxes into
//      one entry, so on a zigzag whose transported differences disagree in sign with the
//      diffused ones (phoenical form) it can create a new extremum; the test shows the case;
//   3. antidiffusion 0 (or Zalesak with zero fluxes) gives the diffused field exactly;
//      diffusion 0 and antidiffusion 0 give V~ back unchanged.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fctlab::limiters {

/// How the diffusion and antidiffusion coefficients are chosen.
/// Pairing with the transport: unlimited, the phoenical filter adds the net diffusion
/// (eta1 - eta2) to the transport's own. boris_book and lcpfct have eta1 - eta2 = eps^2/2, the
/// term that makes forward-Euler centred transport (LCPFCT's own) second order and stable; on a
/// transport that already has it (Lax-Wendroff) or needs none (staggered leapfrog) it is extra
/// diffusion: on the square-wave test of tests/test_fct.cpp, L1 0.45 on Lax-Wendroff against
/// 0.13 on centred Euler. `constant` 1/8, 1/8 has no net diffusion and suits those.
enum class FctCoefficients {
  constant,    ///< eta1 = diffusion, eta2 = antidiffusion (the paper: 1/8, 1/8)
  boris_book,  ///< eta1 = 1/6 + eps^2/3, eta2 = 1/6 - eps^2/6 (Boris & Book 1973/76), eps = Courant
  lcpfct,      ///< LCPFCT's full coefficients, including its s term (Boris et al. 1993), see
               ///< fct_coefficients()
};

/// Which values are antidiffused.
enum class FctForm {
  phoenical,  ///< antidiffusive fluxes from the transported V~ (paper eq. 8)
  explicit_,  ///< antidiffusive fluxes from the diffused V-bar
};

/// Which limiter bounds the antidiffusive fluxes.
enum class FctLimiter {
  boris_book,  ///< paper eq. 9: stencil half-width 1
  widened,     ///< paper eq. 11: stencil half-width 2
  zalesak,     ///< Zalesak (1979) P+/Q+/R+ on the chain's pairs (i, i+1), low order = V-bar,
               ///< bounds of V-bar only (V^n not included)
};

struct FctOptions {
  FctLimiter limiter = FctLimiter::widened;
  double diffusion = 0.125;      ///< eta1 for FctCoefficients::constant (paper eq. 6), >= 0
  double antidiffusion = 0.125;  ///< eta2 for FctCoefficients::constant (paper eq. 8), >= 0
  FctCoefficients coefficients = FctCoefficients::constant;
  FctForm form = FctForm::phoenical;
  /// Zalesak's (1979) prelimiting: an antidiffusive flux that points down the diffused
  /// gradient (F_k Delta_k < 0, i.e. it would flatten) is set to 0 before limiting. Off by
  /// default (the paper's eq. 9 as printed). It changes nothing for `widened` (eq. 11 already
  /// contains S Delta_i) and is passed on to zalesak_limit for `zalesak`.
  bool prelimit = false;
  /// Take S from the diffused difference, S = sign(Delta_k), as LCPFCT does (its
  /// FSGN = SIGN(DIFF1, DIFF) with DIFF the transported-and-diffused difference), instead of
  /// the paper's S = sign(F_k) (eq. 9). The corrected flux then always points up the diffused
  /// gradient, with magnitude at most |F_k|. Off by default; Boris-Book family only.
  bool sign_from_diffused = false;
  /// End rule of a closed chain for the Boris-Book family (header comment, chain ends): false
  /// (default) counts a missing Delta in eq. 9's terms as 0, which forbids antidiffusion
  /// across the first and last interface and keeps the end entries bounded; true leaves it
  /// out of the min, so the end interfaces are antidiffused (limited by |F| and the inner
  /// Delta only) and the end entries may leave the bounds of contract 2 (the others keep
  /// them). Ignored on a ring and by the Zalesak limiter.
  bool open_ends = false;
  /// Stencil half-width of the Boris-Book family (1 = eq. 9, 2 = eq. 11); set from `limiter`.
  int half_width() const { return limiter == FctLimiter::widened ? 2 : 1; }
};

/// The diffusion and antidiffusion coefficients actually used.
struct FctEtas {
  double diffusion = 0.0;      ///< eta1 (nu in LCPFCT)
  double antidiffusion = 0.0;  ///< eta2 (mu in LCPFCT)
};

/// eta1, eta2 of `options.coefficients` at Courant number eps = `courant` (sign ignored):
///   constant    options.diffusion, options.antidiffusion;
///   boris_book  1/6 + eps^2/3,  1/6 - eps^2/6;
///   lcpfct      s = min(1/6, |eps|)^2 / 3,  nu = 1/6 + (eps^2 - s^2)/3 + s,
///               mu = 1/6 - (eps^2 - s^2)/6 + s  (LCPFCT subroutine VELOCITY, uniform grid:
///               NULH = 1/6 + (EPSH + SCRH)(EPSH - SCRH)/3, MULH = 1/4 - NULH/2, both + SCRH).
/// Throws std::invalid_argument for a negative or non-finite constant coefficient.
FctEtas fct_coefficients(const FctOptions& options, double courant);

/// An interacting pair (i, j) of a pair graph: an FD chain's (i, i+1) or an SPH neighbour pair.
struct Pair {
  std::uint32_t i = 0, j = 0;
};

/// Scratch for the Zalesak limiter (sized on first use, grown only when n grows).
class ZalesakWorkspace {
 public:
  std::vector<double> p_plus, p_minus, q_plus, q_minus, r_plus, r_minus, u_max, u_min;
};

/// Scratch arrays, sized on first use and reused (no allocation in the time loop).
class FctWorkspace {
 public:
  /// Block scratch of the streaming kernels (V-bar, F^c; Zalesak's A, R+, R-), or n-sized
  /// scratch of the ring form.
  std::vector<double> diffused, flux, limited, a, b;
  std::vector<Pair> pairs;   ///< the ring's pairs, for FctLimiter::zalesak on a ring
  ZalesakWorkspace zalesak;  ///< for FctLimiter::zalesak
};

/// One FCT correction of one field along a chain of n values (paper eqs. 6-10, or 11).
///   v_old   V^n (n values)
///   v       V~^{n+1} on entry (the transported values, eq. 5), V^{n+1} on exit
///   mass    lumped masses (n values, > 0), or empty for equal masses
///   courant eps = c dt / dx, used by the Courant-dependent coefficient sets
/// Chain ends are closed: no flux leaves the chain (call once per independent segment).
/// Throws std::invalid_argument on mismatched sizes or a bad constant coefficient.
void fct_correct(std::span<const double> v_old, std::span<double> v, std::span<const double> mass,
                 double courant, const FctOptions& options, FctWorkspace& work);

/// Scratch of fct_correct_tied: windows around the ties, or the gathered chain (sized on first
/// use; reserve() sizes it up front, as a solver's constructor does).
class FctTiedWorkspace {
 public:
  void reserve(std::size_t n, std::size_t ties);
  std::vector<double> old_values, new_values, masses;
};

/// fct_correct on a chain some of whose neighbours (k, k + 1) are tied: they moved as one (an
/// FD separable contact while closed, fd/contact.hpp) and enter the filter as one entry, of
/// mass m_k + m_{k+1} and the mass-weighted mean values, whose result both get: the chain as a
/// bonded grid would be with a shared node there. `ties` lists the k, increasing, at least two
/// apart. The result is that of the gathered chain; `windowed` (the default) computes it bit for
/// bit by filtering the pieces between the ties in place and then, for each tie, a window of 16
/// entries each side as one chain, whose 8 nearest the tie it keeps (the FCT result of an entry
/// depends on the input within 4 of it; fct_tied.cpp). It falls back to the gathered chain when
/// a piece between two ties is shorter than 32 entries. Throws std::invalid_argument on
/// mismatched sizes or bad ties.
void fct_correct_tied(std::span<const double> v_old, std::span<double> v,
                      std::span<const double> mass, std::span<const std::size_t> ties,
                      double courant, const FctOptions& options, FctWorkspace& work,
                      FctTiedWorkspace& tied, bool windowed = true);

/// As fct_correct, on a ring: entry n-1 and entry 0 share interface n-1 (periodic test
/// problems, closed loops of particles). All Deltas exist, so there is no end rule.
void fct_correct_periodic(std::span<const double> v_old, std::span<double> v,
                          std::span<const double> mass, double courant, const FctOptions& options,
                          FctWorkspace& work);

/// The plain form of fct_correct: one whole-chain pass per equation (paper eqs. 6-11) over
/// n-sized scratch, the form fct_correct_periodic also uses. fct_correct runs the blocked
/// streaming kernel instead, which must give the same bits; this is its reference in
/// tests/test_fct.cpp (and for a reader, the equations in the order of the paper).
void fct_correct_reference(std::span<const double> v_old, std::span<double> v,
                           std::span<const double> mass, double courant,
                           const FctOptions& options, FctWorkspace& work);

/// Options of zalesak_limit beyond the 1979 defaults.
struct ZalesakOptions {
  /// Set A_p = 0 when A_p (u_low_j - u_low_i) > 0: with +A_p added to i and taken from j, such
  /// a flux runs from the higher to the lower value, down the gradient, i.e. it is diffusive
  /// (Zalesak 1979's prelimiting step; Kuzmin's form).
  bool prelimit = false;
};

/// Zalesak's (1979) limiter on a pair graph.
///   u_low   the low-order solution (n values)
///   u_prev  the previous solution V^n used to widen the bounds (n values), or empty
///   mass    lumped masses m_i (n values, > 0), or empty for equal (unit) masses
///   flux    antidiffusive fluxes A_p of each pair p = (i, j): +A_p is added to m_i u_i and
///           -A_p to m_j u_j. On exit each is multiplied by C_p in [0, 1]:
///           C_p = min(R+_i, R-_j) for A_p > 0 and min(R-_i, R+_j) for A_p < 0, with
///           P+/- the sums of the positive/negative contributions to m_i u_i, Q+/- = m (u_max -
///           u_low) and m (u_min - u_low), R+/- = min(1, Q+/- / P+/-) (R = 1 where P = 0)
///           (Zalesak 1979, Sec. III); the local bounds u_max/u_min are over i and its pair
///           neighbours, of u_low and u_prev.
/// Guarantee: u_low + apply_pair_fluxes(limited flux) lies in [u_min_i, u_max_i] (round-off).
/// Pairs with i == j are ignored (their flux is set to 0). Throws std::invalid_argument on
/// mismatched sizes or an index out of range.
void zalesak_limit(std::span<const Pair> pairs, std::span<const double> u_low,
                   std::span<const double> u_prev, std::span<const double> mass,
                   std::span<double> flux, ZalesakWorkspace& work);
void zalesak_limit(std::span<const Pair> pairs, std::span<const double> u_low,
                   std::span<const double> u_prev, std::span<const double> mass,
                   std::span<double> flux, ZalesakWorkspace& work, const ZalesakOptions& options);

/// Applies pair fluxes: u_i += A_p / m_i, u_j -= A_p / m_j (unit masses when mass is empty).
void apply_pair_fluxes(std::span<const Pair> pairs, std::span<const double> flux,
                       std::span<const double> mass, std::span<double> u);

/// The instruction set the streaming kernels (Boris-Book family on a closed chain, Zalesak on a
/// chain) run with: "baseline" (x86-64 SSE2, or the plain build elsewhere), "avx2",
/// "avx2_reload" (AVX2 with neighbouring values reloaded instead of lane-shifted), "zen1"
/// (per limiter: eq. 9 in the baseline's code VEX-encoded, eq. 11 in the baseline form,
/// Zalesak's in AVX2) or "avx512"; by default the widest the CPU has, except zen1 on Zen 1
/// (where it was measured fastest, fct.cpp default_isa). Every variant gives the same bits
/// (no fused multiply-adds, fct.cpp); the choice only changes speed. fct_kernel_isas() lists
/// those the CPU supports; set_fct_kernel_isa() (for tests and benchmarks; not thread-safe
/// against running kernels) throws std::invalid_argument for an unknown or unsupported name.
std::string fct_kernel_isa();
std::vector<std::string> fct_kernel_isas();
void set_fct_kernel_isa(const std::string& name);

/// Names for the scene file and `fctlab list`. parse_* throw std::invalid_argument with a
/// message that lists the allowed names.
FctLimiter parse_fct_limiter(const std::string& name);            // boris_book | widened | zalesak
FctCoefficients parse_fct_coefficients(const std::string& name);  // constant | boris_book | lcpfct
FctForm parse_fct_form(const std::string& name);                  // phoenical | explicit
std::vector<std::string> fct_limiter_names();
std::vector<std::string> fct_coefficient_names();
std::vector<std::string> fct_form_names();
/// The scene-file name of each value (inverse of parse_*), for resolved.yaml.
std::string fct_limiter_name(FctLimiter l);
std::string fct_coefficients_name(FctCoefficients c);
std::string fct_form_name(FctForm f);
/// One-line description of each name, for `fctlab list`.
std::string describe_fct_limiter(FctLimiter l);
std::string describe_fct_coefficients(FctCoefficients c);
std::string describe_fct_form(FctForm f);

}  // namespace fctlab::limiters
