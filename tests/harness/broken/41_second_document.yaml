# error: broken/41_second_document.yaml:5:1: a second YAML document
name: x
duration_s: 5

---
name: y
bogus_key: 1
