"""Python/matplotlib equivalents of the v5.1 MATLAB post-processors (issue 8)."""
