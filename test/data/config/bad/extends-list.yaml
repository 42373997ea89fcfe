extends: [a.yaml]
