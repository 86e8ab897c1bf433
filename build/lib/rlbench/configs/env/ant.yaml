# Gymnasium Ant-v4 on MJX (its ant.xml; v4's default observation, without contact forces)
defaults:
  - schema
  - _self_

name: ant
