"""What the cargo feels: item accelerations, packaging, spectra, shock, fatigue and comfort."""
