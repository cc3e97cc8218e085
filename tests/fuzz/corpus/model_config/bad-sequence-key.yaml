mesh: {[elements]: 3}
