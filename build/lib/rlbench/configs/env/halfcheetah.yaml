# Gymnasium HalfCheetah-v4 on MJX (its half_cheetah.xml)
defaults:
  - schema
  - _self_

name: halfcheetah
