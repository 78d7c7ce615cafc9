# Stability on stiff and extreme cases (issue 5). The format is in studies/stability.hpp; the
# quick variant that the tests run is stability_quick.yaml.
#
# Measures, for each case and method (discretisation x stabilisation x integrator), the
# largest stable Courant number by bisection (to 3 %), or the outcome and errors at a given
# Courant number, or the spacing limits of the machine.
#
# The stability test: a run of N wave transits (test.transits = 3 unless the case says
# otherwise; one transit = the sum over bodies of length / wave speed) is STABLE when it
# completes (no non-finite value; the run loop's instability detection, total energy above
# twice the largest exact energy so far, does not fire; no other numerical failure, e.g. a Newton iteration
# that does not converge) and its total energy has not grown by more than 1 %
# (test.energy_growth). The Courant number is relative to each discretisation's stable step
# estimate (max_stable_dt; with artificial viscosity it includes the viscous limit).
#
# Cases:
#   known            leapfrog FD at Courant 0.5 (stable) and 1.2 (unstable: the limit is 1)
#   flyer            the paper's scene, every method under six integrators
#   al_on_steel      two materials, separable contact
#   impedance_162    stiff 1: steel bonded to foam, impedance contrast 162:1 (>= 100:1)
#   viscous_fine     stiff 2: strong artificial viscosity (alpha = beta = 4) at fine spacing,
#                    explicit against implicit (SDIRK), IMEX and multirate integrators
#   thin_soft_layer  stiff 3: a 2 mm foam layer bonded between steel bodies (multirate)
#   speed_decades    extreme: impact speed 0.05 to 500 m/s, relative errors at Courant 0.5
#   h_over_dx        extreme: SPH h/dx 1.0 to 2.0 (largest stable Courant number), and
#   h_over_dx_errors   the errors at Courant 0.5
#   jitter           extreme: particle disorder up to 20 % of the spacing (method.sph.jitter)
#   long_run         extreme: 1, 10 and 100 wave transits, energy drift
#   spacing_limits   extreme: the coarsest spacing a scene accepts, the memory guard, and a run
#                    at 5 % of the memory guard's point count
#
# Run:   build/fctlab study studies/stability.yaml --out out/stability        (~15 min)
# Look:  out/stability/stability.md, stability.png, stability_<case>.png; stability.csv.
study: stability
kind: stability
description: >-
  Largest stable Courant number (bisection to 3 %, 3 wave transits, energy growth <= 1 %) of FD,
  SPH and FV methods under built-in, SUNDIALS and multirate integrators, on the flyer scene, two
  materials, three stiff scenes, and the extreme cases (impact speed over four decades, h/dx 1 to
  2, 100 transits, the spacing limits of the machine).
test: {transits: 3, energy_growth: 0.01}
bisection: {start: 0.5, min: 0.02, max: 10, tolerance: 0.03, max_runs: 24}
budget: {max_run_seconds: 30}
grid:
  discretisations:
    - fd
    - sph
    - label: fv
      set: [method.discretisation=fv]
      integrators: [forward_euler]
      stabilisations:
        - {label: godunov, set: [method.stabilisation=none, method.fv.limiter=none]}
        - {label: mc,      set: [method.stabilisation=none, method.fv.limiter=mc]}
        - fct/zalesak
    - label: fv_muscl
      set: [method.discretisation=fv, method.fv.time=semi_discrete]
      integrators: [forward_euler, ssprk2, ssprk3]
      stabilisations:
        - {label: mc, set: [method.stabilisation=none, method.fv.limiter=mc]}
  stabilisations: [none, viscosity, fct/boris_book, fct/widened, fct/zalesak]
  integrators: [leapfrog, forward_euler, ssprk2, ssprk3, ARKODE_BOGACKI_SHAMPINE_4_2_3, ARKODE_DORMAND_PRINCE_7_4_5]
cases:
  - label: known
    title: "known answers: leapfrog FD is stable at Courant 0.5 and unstable at 1.2"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=2.5e-4]
    mode: fixed
    cfls: [0.5, 1.2]
    grid: {discretisations: [fd], stabilisations: [none], integrators: [leapfrog]}
  - label: flyer
    title: "the paper's flyer scene (steel on steel, separable contact), 0.25 mm spacing"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=2.5e-4]
  - label: al_on_steel
    title: "two materials: aluminium flyer on steel, 0.25 mm spacing"
    scene: scenes/al_on_steel.yaml
    set: [method.spacing=2.5e-4]
    grid:
      discretisations: [fd, sph]
      stabilisations: [none, viscosity, fct/widened]
      integrators: [leapfrog, ssprk3]
  - label: impedance_162
    title: "stiff 1: steel bonded to foam, impedance contrast 162:1, 0.5 mm spacing"
    scene: scenes/steel_foam_bonded.yaml
    set: [method.spacing=5e-4]
    grid:
      discretisations: [fd, sph]
      stabilisations: [none, viscosity, fct/widened]
      integrators: [leapfrog, ssprk3, ARKODE_SDIRK_2_1_2, ark_imex, mri, cvode_bdf]
  - label: viscous_fine
    title: "stiff 2: strong artificial viscosity (alpha = beta = 4) at 0.125 mm, one transit"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=1.25e-4, method.viscosity.alpha=4, method.viscosity.beta=4]
    transits: 1
    grid:
      discretisations: [fd, sph]
      stabilisations: [viscosity]
      integrators: [leapfrog, ssprk3, ARKODE_SDIRK_2_1_2, ARKODE_TRBDF2_3_3_2, ark_imex, mri]
  - label: thin_soft_layer
    title: "stiff 3: a 2 mm foam layer bonded between steel bodies, 0.25 mm spacing"
    scene: scenes/steel_soft_layer.yaml
    set: [method.spacing=2.5e-4]
    grid:
      discretisations: [fd, sph]
      stabilisations: [none, viscosity]
      integrators: [leapfrog, ssprk3, mri, ark_imex, ARKODE_SDIRK_2_1_2]
  - label: speed_decades
    title: "extreme: impact speed 0.05 to 500 m/s (four decades), errors relative to the speed"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=2.5e-4]
    mode: fixed
    cfls: [0.5]
    transits: 1.5
    sweep: {key: bodies.0.velocity, values: [0.05, 0.5, 5, 50, 500]}
    invariance: 0.01
    grid:
      discretisations:
        - fd
        - sph
        - {label: sph_sym, set: [method.discretisation=sph, method.sph.form=symmetric]}
        - {label: fv, set: [method.discretisation=fv], integrators: [forward_euler], stabilisations: [none, fct/zalesak]}
      stabilisations: [none, viscosity, fct/widened]
      integrators: [leapfrog]
  - label: h_over_dx
    title: "extreme: SPH smoothing length h/dx from 1.0 to 2.0, largest stable Courant number"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=2.5e-4]
    sweep: {key: method.sph.h_over_dx, values: [1.0, 1.2, 1.4, 1.6, 1.8, 2.0]}
    grid:
      discretisations:
        - sph
        - {label: sph_gc, set: [method.discretisation=sph, method.sph.gradient_correction=true]}
        - {label: sph_wendland, set: [method.discretisation=sph, method.sph.kernel=wendland_c2]}
      stabilisations: [none, fct/widened]
      integrators: [leapfrog]
  - label: h_over_dx_errors
    title: "extreme: SPH smoothing length h/dx from 1.0 to 2.0, errors at Courant 0.5"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=2.5e-4]
    mode: fixed
    cfls: [0.5]
    transits: 1.5
    sweep: {key: method.sph.h_over_dx, values: [1.0, 1.2, 1.4, 1.6, 1.8, 2.0]}
    grid:
      discretisations:
        - sph
        - {label: sph_gc, set: [method.discretisation=sph, method.sph.gradient_correction=true]}
        - {label: sph_wendland, set: [method.discretisation=sph, method.sph.kernel=wendland_c2]}
      stabilisations: [none, fct/widened]
      integrators: [leapfrog]
  - label: jitter
    title: "extreme: particles disordered by a random jitter of up to 20 % of the spacing"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=2.5e-4, method.sph.jitter.seed=1]
    sweep: {key: method.sph.jitter.fraction, values: [0, 0.02, 0.05, 0.1, 0.2]}
    grid:
      discretisations:
        - sph
        - {label: sph_gc, set: [method.discretisation=sph, method.sph.gradient_correction=true]}
      stabilisations: [none, viscosity, fct/widened]
      integrators: [leapfrog]
  - label: long_run
    title: "extreme: 1, 10 and 100 wave transits at 0.5 mm, energy drift"
    scene: scenes/flyer_impact.yaml
    set: [method.spacing=5e-4]
    mode: fixed
    cfls: [0.5]
    sweep: {key: transits, values: [1.5, 10.5, 100.5]}
    grid:
      discretisations:
        - fd
        - sph
        - {label: sph_sym, set: [method.discretisation=sph, method.sph.form=symmetric]}
        - {label: fv, set: [method.discretisation=fv], integrators: [forward_euler], stabilisations: [none, fct/zalesak]}
      stabilisations: [none, viscosity, fct/widened]
      integrators: [leapfrog, ssprk3]
  - label: spacing_limits
    title: "extreme: the coarsest spacing a scene accepts, the memory guard, and a run at 5 % of its point count"
    scene: scenes/flyer_impact.yaml
    mode: spacing_limits
    cfls: [0.5]
    memory_fraction: 0.05
    steps: 20
    grid:
      discretisations:
        - fd
        - sph
        - {label: fv, set: [method.discretisation=fv], integrators: [forward_euler], stabilisations: [none]}
      stabilisations: [none]
      integrators: [leapfrog]
plot: plots/stability.py
