# No prior (for methods that need none).
name: none
