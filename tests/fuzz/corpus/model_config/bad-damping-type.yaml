damping: {type: viscous}
