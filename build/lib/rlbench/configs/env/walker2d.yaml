# Gymnasium Walker2d-v4 on MJX (its walker2d.xml)
defaults:
  - schema
  - _self_

name: walker2d
