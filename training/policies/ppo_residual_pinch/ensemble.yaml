members:
- seed0
- seed1
- seed2
