"""What a plan directory holds and how it is written."""
