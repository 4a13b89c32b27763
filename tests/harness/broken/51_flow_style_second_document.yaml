# error: 51_flow_style_second_document.yaml:3:1: a second YAML document
{name: x, duration_s: 5}
--- {unknown: 1}
