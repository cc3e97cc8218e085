actuators: {type: point}
