actuators: [3]
