sim: 5
control: [1]
