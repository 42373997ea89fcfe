#set extends=default.yaml
