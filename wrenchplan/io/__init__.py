"""File I/O at the edges: parse and validate input files, write outputs atomically."""
