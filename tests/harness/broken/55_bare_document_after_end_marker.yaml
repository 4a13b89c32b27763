# error: 55_bare_document_after_end_marker.yaml:5:1: a second YAML document
name: x
duration_s: 0.5
...
bogus: 1
