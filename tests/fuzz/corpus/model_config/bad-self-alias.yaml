geometry: &g [*g]
