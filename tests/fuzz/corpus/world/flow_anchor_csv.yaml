{seed: 4, physics: {dt_us: 500}, walls: [{point_W_m: &p [1, 0, 0]}], initial: {v_WB_W_m_s: *p}, pushes: [{profile: csv, csv: push.csv}]}
