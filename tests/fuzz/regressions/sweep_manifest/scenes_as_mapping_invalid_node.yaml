scenes: {a: b}
