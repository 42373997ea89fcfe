extends: no-such-file.yaml
