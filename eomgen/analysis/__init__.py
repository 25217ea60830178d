"""Questions the seed asks of a system: brackets, conservation, integrability, time reversal."""
