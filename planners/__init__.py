"""Task planning (fold, flatten, pick plans over graph nodes) and Baxter motion planning."""
