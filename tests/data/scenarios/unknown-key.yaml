# A scenario with a misspelt key in a nested map (observer.edge.kapa), for the file-loading test.
name: unknown-key
motion: prescribed
agents:
  - id: 1
    trajectory:
      - circle: {center: [0, 0, 0], radius: 1, omega: 1}
  - id: 2
    trajectory:
      - constant: [3, 0, 0]
edges:
  - [1, 2]
leader: 1
observer:
  edge: {kapa: 10, M0: 100}
