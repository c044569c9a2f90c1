"""Ground truth: rsmgi scenes exported to Mitsuba 3 and path traced in the same units."""
