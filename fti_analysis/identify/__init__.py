"""Know your wall: the contact and the sensor identified from a log (being built)."""
