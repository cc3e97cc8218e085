element: von_karman_beam
mesh: {elements: +5}
actuators:
  - {type: point, x: 0.5, direction: theta, magnitude: 2}
