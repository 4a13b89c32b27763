# error: 50_seed_out_of_range.yaml:4:7: seed: '18446744073709551616' is out of range
name: x
duration_s: 5
seed: 18446744073709551616
