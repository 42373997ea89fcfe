control.nmpc.steps: 20
