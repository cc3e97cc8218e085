damping: {alpha: .nan}
