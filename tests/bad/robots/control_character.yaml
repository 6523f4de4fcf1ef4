name: esc
# a raw ESC byte: 
wheels:
  - {name: w, a: 0.1, dx: 0, dy: 0}
