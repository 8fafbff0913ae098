# F-16 low-fidelity model of Stevens & Lewis (Aircraft Control and Simulation, 2nd ed., 1992),
# tables as reduced by Morelli and published by NASA in DAVE-ML (F16_aero.dml). alpha -10..45 deg.
#
# The tables ship with this example in data/f16-stevens-lewis (tables-daveml/, engine/; sources and
# licences in data/README.md); data_dir is relative to this file, and
# `load_tabulated_model(path, data_dir=...)` overrides it.
name: f16_stevens_lewis
description: F-16 of Stevens & Lewis (Morelli/DAVE-ML tables), 6-DOF, engine at commanded power (no lag).
references:
  - "Stevens & Lewis, Aircraft Control and Simulation, 2nd ed., Wiley 1992, sec. 3.4-3.6 and App. A"
  - "Garza & Morelli, NASA TM-2003-212145; NASA DAVE-ML F16_aero.dml"
units: english            # ft, slug, lbf, s
data_dir: data/f16-stevens-lewis
atmosphere: stevens_lewis # the book's ADC routine
g: 32.17
geometry: {S: 300.0, b: 30.0, cbar: 11.32}
mass: {m: 636.94, Ixx: 9496.0, Iyy: 55814.0, Izz: 63100.0, Ixz: 982.0, hx: 160.0, xcg: 0.35, xcgr: 0.35}
altitude: 0.0
controls:
  elevator: {unit: deg, min: -25, max: 25, description: "elevator (stabilator), trailing edge down positive"}
  aileron:  {unit: deg, min: -21.5, max: 21.5}
  rudder:   {unit: deg, min: -30, max: 30}
  throttle: {unit: "-", min: 0, max: 1, default: 0.15}

tables:
  CX:   {file: tables-daveml/CX.csv,  axes: ["elevator[deg]", "alpha[deg]"]}
  CZ0:  {file: tables-daveml/CZ0.csv, axes: ["alpha[deg]"]}
  Cm0:  {file: tables-daveml/Cm0.csv, axes: ["elevator[deg]", "alpha[deg]"]}
  Cl0:  {file: tables-daveml/Cl0.csv, axes: ["abs_beta[deg]", "alpha[deg]"]}
  Cn0:  {file: tables-daveml/Cn0.csv, axes: ["abs_beta[deg]", "alpha[deg]"]}
  dlda: {file: tables-daveml/dlda.csv, axes: ["beta[deg]", "alpha[deg]"]}
  dldr: {file: tables-daveml/dldr.csv, axes: ["beta[deg]", "alpha[deg]"]}
  dnda: {file: tables-daveml/dnda.csv, axes: ["beta[deg]", "alpha[deg]"]}
  dndr: {file: tables-daveml/dndr.csv, axes: ["beta[deg]", "alpha[deg]"]}
  CXq:  {file: tables-daveml/CXq.csv, axes: ["alpha[deg]"]}
  CYp:  {file: tables-daveml/CYp.csv, axes: ["alpha[deg]"]}
  CYr:  {file: tables-daveml/CYr.csv, axes: ["alpha[deg]"]}
  CZq:  {file: tables-daveml/CZq.csv, axes: ["alpha[deg]"]}
  Clp:  {file: tables-daveml/Clp.csv, axes: ["alpha[deg]"]}
  Clr:  {file: tables-daveml/Clr.csv, axes: ["alpha[deg]"]}
  Cmq:  {file: tables-daveml/Cmq.csv, axes: ["alpha[deg]"]}
  Cnp:  {file: tables-daveml/Cnp.csv, axes: ["alpha[deg]"]}
  Cnr:  {file: tables-daveml/Cnr.csv, axes: ["alpha[deg]"]}
  # engine (Stevens & Lewis sec. 3.4): thrust tables, rows Mach, columns altitude [ft]
  T_idle: {file: engine/thrust_idle_lbf.csv, axes: [mach, altitude]}
  T_mil:  {file: engine/thrust_mil_lbf.csv,  axes: [mach, altitude]}
  T_max:  {file: engine/thrust_max_lbf.csv,  axes: [mach, altitude]}
  # TGEAR: power [%] = 64.94 thtl (thtl <= 0.77), 217.38 thtl - 117.38 above (repeated breakpoint = jump)
  tgear:
    axes: [throttle]
    breakpoints: [[0.0, 0.77, 0.77, 1.0]]
    values: [0.0, 50.0038, 50.0026, 100.0]
  # blending of the idle / military / maximum tables by power (the book's THRUST function)
  w_idle: {axes: [power], breakpoints: [[0, 50, 100]], values: [1, 0, 0]}
  w_mil:  {axes: [power], breakpoints: [[0, 50, 100]], values: [0, 1, 0]}
  w_max:  {axes: [power], breakpoints: [[0, 50, 100]], values: [0, 0, 1]}

derived:
  power:      [{table: tgear}]       # engine at commanded power (the power lag has no effect on equilibria)
  blend_idle: [{table: w_idle}]
  blend_mil:  [{table: w_mil}]
  blend_max:  [{table: w_max}]

coefficients:          # Morelli / DAVE-ML build-up, angles in deg; phat = b p/2V, qhat = cbar q/2V, rhat = b r/2V
  force_axes: body
  CX:
    - {table: CX}
    - {table: CXq, factors: [qhat]}
  CY:
    - {coef: -0.02, factors: ["beta[deg]"]}
    - {coef: 0.021/20, factors: ["aileron[deg]"]}
    - {coef: 0.086/30, factors: ["rudder[deg]"]}
    - {table: CYp, factors: [phat]}
    - {table: CYr, factors: [rhat]}
  CZ:                  # CZ0 (1 - (beta/57.3)^2) - 0.19 el/25 + qhat CZq
    - {table: CZ0}
    - {table: CZ0, coef: -1/57.3**2, factors: ["beta[deg]", "beta[deg]"]}
    - {coef: -0.19/25, factors: ["elevator[deg]"]}
    - {table: CZq, factors: [qhat]}
  Cl:
    - {table: Cl0, factors: [sign_beta]}
    - {table: dlda, coef: 1/20, factors: ["aileron[deg]"]}
    - {table: dldr, coef: 1/30, factors: ["rudder[deg]"]}
    - {table: Clp, factors: [phat]}
    - {table: Clr, factors: [rhat]}
  Cm:                  # + CZ (xcgr - xcg), added by the model
    - {table: Cm0}
    - {table: Cmq, factors: [qhat]}
  Cn:                  # - CY (xcgr - xcg) cbar/b, added by the model
    - {table: Cn0, factors: [sign_beta]}
    - {table: dnda, coef: 1/20, factors: ["aileron[deg]"]}
    - {table: dndr, coef: 1/30, factors: ["rudder[deg]"]}
    - {table: Cnp, factors: [phat]}
    - {table: Cnr, factors: [rhat]}

thrust:                # lbf along body x
  - {table: T_idle, factors: [blend_idle]}
  - {table: T_mil,  factors: [blend_mil]}
  - {table: T_max,  factors: [blend_max]}
