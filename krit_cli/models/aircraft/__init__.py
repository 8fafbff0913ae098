"""Aircraft models and their aircraft-specific numerics.

  rigid_body.py       body-axis moment equations (Stevens & Lewis c1..c9) shared by every aircraft
  fighter.py          the built-in hypothetical fighter (fighter_open, fighter, fighter_rollcoupling)
  tables.py           coefficient-table interpolation kernels (linear, cubic, smoothed)
  tabulated*.py       aircraft from coefficient tables (docs/tabulated-models.md)
  trim.py             steady flight: least squares with bounds, turn / spin kinematics
"""
