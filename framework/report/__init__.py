"""What a run shows: figures, pictures, animations, the HTML report, output files."""
