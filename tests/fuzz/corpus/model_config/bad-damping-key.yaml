damping: {type: rayleigh, gamma: 0.1}
