"""One module per `roboassist` verb; each is a thin `main(argv)` over library functions, its
options a dataclass parsed by draccus (so every field is a `--a.b=c` flag)."""
