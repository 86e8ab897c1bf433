# Gymnasium Hopper-v4 on MJX (its hopper.xml, RK4 integrator)
defaults:
  - schema
  - _self_

name: hopper
