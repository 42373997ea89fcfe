true: {a: 1}
