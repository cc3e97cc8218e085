actuators:
  - {type: point, dir: w}
