# error: a scenario is a mapping
- name: x
