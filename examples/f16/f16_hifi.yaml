# F-16 high-fidelity aerodynamics (NASA TP-1538 wind-tunnel data, alpha -20..90 deg, beta +-30 deg) with the
# build-up of the University of Minnesota nonlinear F-16 simulation (Russell 2003, nlplant.c), written as a
# tabulated krit model. Engine, mass and geometry as in Stevens & Lewis.
#
# The .dat tables ship with this example in data/f16-nasa-tp1538-hifi (NASA TP-1538, see data/README.md;
# data_dir is relative to this file); the engine tables are read from ../f16-stevens-lewis/engine.
# Modelling choices (see docs/tabulated-models.md): the leading-edge flap follows its static schedule
# lef = 1.38 alpha - 9.05 qbar/ps + 1.45 deg (qbar/ps = 0.7 M^2), limited to 0..25 deg; the LEF tables
# (ALPHA2 grid, -20..45 deg) are evaluated at alpha clipped to that range; dail = ail/21.5, drud = rud/30;
# dCm_ds = 0 (as in the UMN code); the UMN slip in dZ/dq is not reproduced (delta_CZq_lef is used).
name: f16_hifi
description: F-16 high-fidelity (NASA TP-1538 / UMN) aerodynamics, alpha -20..90 deg, static LEF schedule.
references:
  - "Nguyen et al., NASA TP-1538, 1979"
  - "R. S. Russell, Non-linear F-16 Simulation using Simulink and Matlab, University of Minnesota, 2003"
units: english
data_dir: data/f16-nasa-tp1538-hifi
atmosphere: stevens_lewis
g: 32.17
geometry: {S: 300.0, b: 30.0, cbar: 11.32}
mass: {m: 636.94, Ixx: 9496.0, Iyy: 55814.0, Izz: 63100.0, Ixz: 982.0, hx: 160.0, xcg: 0.30, xcgr: 0.35}
controls:
  elevator: {unit: deg, min: -25, max: 25}
  aileron:  {unit: deg, min: -21.5, max: 21.5}
  rudder:   {unit: deg, min: -30, max: 30}
  throttle: {unit: "-", min: 0, max: 1, default: 0.15}

tables:
  Cx: {file: CX0120_ALPHA1_BETA1_DH1_201.dat, format: dat, breakpoint_files: [DH1.dat, BETA1.dat, ALPHA1.dat], axes: ["elevator[deg]", "beta[deg]", "alpha[deg]"]}
  Cx_dh0: {file: CX0120_ALPHA1_BETA1_DH1_201.dat, format: dat, breakpoint_files: [DH1.dat, BETA1.dat, ALPHA1.dat], axes: [zero, "beta[deg]", "alpha[deg]"]}
  Cz: {file: CZ0120_ALPHA1_BETA1_DH1_301.dat, format: dat, breakpoint_files: [DH1.dat, BETA1.dat, ALPHA1.dat], axes: ["elevator[deg]", "beta[deg]", "alpha[deg]"]}
  Cz_dh0: {file: CZ0120_ALPHA1_BETA1_DH1_301.dat, format: dat, breakpoint_files: [DH1.dat, BETA1.dat, ALPHA1.dat], axes: [zero, "beta[deg]", "alpha[deg]"]}
  Cm: {file: CM0120_ALPHA1_BETA1_DH1_101.dat, format: dat, breakpoint_files: [DH1.dat, BETA1.dat, ALPHA1.dat], axes: ["elevator[deg]", "beta[deg]", "alpha[deg]"]}
  Cm_dh0: {file: CM0120_ALPHA1_BETA1_DH1_101.dat, format: dat, breakpoint_files: [DH1.dat, BETA1.dat, ALPHA1.dat], axes: [zero, "beta[deg]", "alpha[deg]"]}
  Cn: {file: CN0120_ALPHA1_BETA1_DH2_501.dat, format: dat, breakpoint_files: [DH2.dat, BETA1.dat, ALPHA1.dat], axes: ["elevator[deg]", "beta[deg]", "alpha[deg]"]}
  Cn_dh0: {file: CN0120_ALPHA1_BETA1_DH2_501.dat, format: dat, breakpoint_files: [DH2.dat, BETA1.dat, ALPHA1.dat], axes: [zero, "beta[deg]", "alpha[deg]"]}
  Cl: {file: CL0120_ALPHA1_BETA1_DH2_601.dat, format: dat, breakpoint_files: [DH2.dat, BETA1.dat, ALPHA1.dat], axes: ["elevator[deg]", "beta[deg]", "alpha[deg]"]}
  Cl_dh0: {file: CL0120_ALPHA1_BETA1_DH2_601.dat, format: dat, breakpoint_files: [DH2.dat, BETA1.dat, ALPHA1.dat], axes: [zero, "beta[deg]", "alpha[deg]"]}
  Cy: {file: CY0320_ALPHA1_BETA1_401.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA1.dat], axes: ["beta[deg]", "alpha[deg]"]}
  Cx_lef: {file: CX0820_ALPHA2_BETA1_202.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cz_lef: {file: CZ0820_ALPHA2_BETA1_302.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cm_lef: {file: CM0820_ALPHA2_BETA1_102.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cy_lef: {file: CY0820_ALPHA2_BETA1_402.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cn_lef: {file: CN0820_ALPHA2_BETA1_502.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cl_lef: {file: CL0820_ALPHA2_BETA1_602.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cy_a20_lef: {file: CY0920_ALPHA2_BETA1_404.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cn_a20_lef: {file: CN0920_ALPHA2_BETA1_505.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cl_a20_lef: {file: CL0920_ALPHA2_BETA1_605.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA2.dat], axes: ["beta[deg]", "alpha_lef"]}
  Cy_a20: {file: CY0620_ALPHA1_BETA1_403.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA1.dat], axes: ["beta[deg]", "alpha[deg]"]}
  Cn_a20: {file: CN0620_ALPHA1_BETA1_504.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA1.dat], axes: ["beta[deg]", "alpha[deg]"]}
  Cl_a20: {file: CL0620_ALPHA1_BETA1_604.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA1.dat], axes: ["beta[deg]", "alpha[deg]"]}
  Cy_r30: {file: CY0720_ALPHA1_BETA1_405.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA1.dat], axes: ["beta[deg]", "alpha[deg]"]}
  Cn_r30: {file: CN0720_ALPHA1_BETA1_503.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA1.dat], axes: ["beta[deg]", "alpha[deg]"]}
  Cl_r30: {file: CL0720_ALPHA1_BETA1_603.dat, format: dat, breakpoint_files: [BETA1.dat, ALPHA1.dat], axes: ["beta[deg]", "alpha[deg]"]}
  CXq: {file: CX1120_ALPHA1_204.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CZq: {file: CZ1120_ALPHA1_304.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CMq: {file: CM1120_ALPHA1_104.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CYp: {file: CY1220_ALPHA1_408.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CNp: {file: CN1220_ALPHA1_508.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CLp: {file: CL1220_ALPHA1_608.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CYr: {file: CY1320_ALPHA1_406.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CNr: {file: CN1320_ALPHA1_506.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  CLr: {file: CL1320_ALPHA1_606.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  dCn_beta: {file: CN9999_ALPHA1_brett.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  dCl_beta: {file: CL9999_ALPHA1_brett.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  dCm: {file: CM9999_ALPHA1_brett.dat, format: dat, breakpoint_files: [ALPHA1.dat], axes: ["alpha[deg]"]}
  dCXq_lef: {file: CX1420_ALPHA2_205.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCZq_lef: {file: CZ1420_ALPHA2_305.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCMq_lef: {file: CM1420_ALPHA2_105.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCYp_lef: {file: CY1520_ALPHA2_409.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCNp_lef: {file: CN1520_ALPHA2_509.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCLp_lef: {file: CL1520_ALPHA2_609.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCYr_lef: {file: CY1620_ALPHA2_407.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCNr_lef: {file: CN1620_ALPHA2_507.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  dCLr_lef: {file: CL1620_ALPHA2_607.dat, format: dat, breakpoint_files: [ALPHA2.dat], axes: ["alpha_lef"]}
  eta_el: {file: ETA_DH1_brett.dat, format: dat, breakpoint_files: [DH1.dat], axes: ["elevator[deg]"]}
  clip_alpha_lef: {axes: ["alpha[deg]"], breakpoints: [[-21, -20, 45, 46]], values: [-20, -20, 45, 45]}
  clip_lef: {axes: [lef_cmd], breakpoints: [[-1, 0, 25, 26]], values: [0, 0, 25, 25]}
  # engine of Stevens & Lewis
  T_idle: {file: ../f16-stevens-lewis/engine/thrust_idle_lbf.csv, axes: [mach, altitude]}
  T_mil:  {file: ../f16-stevens-lewis/engine/thrust_mil_lbf.csv,  axes: [mach, altitude]}
  T_max:  {file: ../f16-stevens-lewis/engine/thrust_max_lbf.csv,  axes: [mach, altitude]}
  tgear: {axes: [throttle], breakpoints: [[0.0, 0.77, 0.77, 1.0]], values: [0.0, 50.0038, 50.0026, 100.0]}
  w_idle: {axes: [power], breakpoints: [[0, 50, 100]], values: [1, 0, 0]}
  w_mil:  {axes: [power], breakpoints: [[0, 50, 100]], values: [0, 1, 0]}
  w_max:  {axes: [power], breakpoints: [[0, 50, 100]], values: [0, 0, 1]}

derived:
  zero: []                                   # constant 0 (horizontal tail at 0 for the increments)
  alpha_lef: [{table: clip_alpha_lef}]        # deg, within the ALPHA2 grid
  lef_cmd: [{coef: 1.38, factors: ["alpha[deg]"]}, {coef: -9.05*0.7, factors: [mach, mach]}, {coef: 1.45}]
  lef: [{table: clip_lef}]                    # deg, 0..25
  dlef: [{coef: 1.0}, {coef: -1/25, factors: [lef]}]
  eta: [{table: eta_el}]
  power: [{table: tgear}]
  blend_idle: [{table: w_idle}]
  blend_mil: [{table: w_mil}]
  blend_max: [{table: w_max}]

coefficients:
  force_axes: body
  CX:
    - {table: Cx}
    - {table: Cx_lef, factors: [dlef]}
    - {table: Cx_dh0, coef: -1, factors: [dlef]}
    - {table: CXq, factors: [qhat]}
    - {table: dCXq_lef, factors: [qhat, dlef]}
  CZ:
    - {table: Cz}
    - {table: Cz_lef, factors: [dlef]}
    - {table: Cz_dh0, coef: -1, factors: [dlef]}
    - {table: CZq, factors: [qhat]}
    - {table: dCZq_lef, factors: [qhat, dlef]}
  Cm:                                        # + CZ (xcgr - xcg), added by the model
    - {table: Cm, factors: [eta]}
    - {table: Cm_lef, factors: [dlef]}
    - {table: Cm_dh0, coef: -1, factors: [dlef]}
    - {table: CMq, factors: [qhat]}
    - {table: dCMq_lef, factors: [qhat, dlef]}
    - {table: dCm}
  CY:
    - {table: Cy}
    - {table: Cy_lef, factors: [dlef]}
    - {table: Cy, coef: -1, factors: [dlef]}
    - {table: Cy_a20, coef: 1/21.5, factors: ["aileron[deg]"]}
    - {table: Cy, coef: -1/21.5, factors: ["aileron[deg]"]}
    - {table: Cy_a20_lef, coef: 1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cy_lef, coef: -1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cy_a20, coef: -1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cy, coef: 1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cy_r30, coef: 1/30, factors: ["rudder[deg]"]}
    - {table: Cy, coef: -1/30, factors: ["rudder[deg]"]}
    - {table: CYr, factors: [rhat]}
    - {table: dCYr_lef, factors: [rhat, dlef]}
    - {table: CYp, factors: [phat]}
    - {table: dCYp_lef, factors: [phat, dlef]}
  Cn:                                        # - CY (xcgr - xcg) cbar/b, added by the model
    - {table: Cn}
    - {table: Cn_lef, factors: [dlef]}
    - {table: Cn_dh0, coef: -1, factors: [dlef]}
    - {table: Cn_a20, coef: 1/21.5, factors: ["aileron[deg]"]}
    - {table: Cn_dh0, coef: -1/21.5, factors: ["aileron[deg]"]}
    - {table: Cn_a20_lef, coef: 1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cn_lef, coef: -1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cn_a20, coef: -1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cn_dh0, coef: 1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cn_r30, coef: 1/30, factors: ["rudder[deg]"]}
    - {table: Cn_dh0, coef: -1/30, factors: ["rudder[deg]"]}
    - {table: CNr, factors: [rhat]}
    - {table: dCNr_lef, factors: [rhat, dlef]}
    - {table: CNp, factors: [phat]}
    - {table: dCNp_lef, factors: [phat, dlef]}
    - {table: dCn_beta, factors: ["beta[deg]"]}
  Cl:
    - {table: Cl}
    - {table: Cl_lef, factors: [dlef]}
    - {table: Cl_dh0, coef: -1, factors: [dlef]}
    - {table: Cl_a20, coef: 1/21.5, factors: ["aileron[deg]"]}
    - {table: Cl_dh0, coef: -1/21.5, factors: ["aileron[deg]"]}
    - {table: Cl_a20_lef, coef: 1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cl_lef, coef: -1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cl_a20, coef: -1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cl_dh0, coef: 1/21.5, factors: ["aileron[deg]", dlef]}
    - {table: Cl_r30, coef: 1/30, factors: ["rudder[deg]"]}
    - {table: Cl_dh0, coef: -1/30, factors: ["rudder[deg]"]}
    - {table: CLr, factors: [rhat]}
    - {table: dCLr_lef, factors: [rhat, dlef]}
    - {table: CLp, factors: [phat]}
    - {table: dCLp_lef, factors: [phat, dlef]}
    - {table: dCl_beta, factors: ["beta[deg]"]}

thrust:
  - {table: T_idle, factors: [blend_idle]}
  - {table: T_mil,  factors: [blend_mil]}
  - {table: T_max,  factors: [blend_max]}
