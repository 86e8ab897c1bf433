# A tiny probe task (not from the study) for fast tests of the whole pipeline
defaults:
  - schema
  - _self_

name: pointmass
episode_length: 50
