name: sensor
robot: {primitives: [{type: box, size: [1, 1, 1]}]}
sensor: {dropouts: [[0, 1], [2, 1]], outlier_probability: 0.1, outlier_sigma: 1, delay_ticks: 3}
