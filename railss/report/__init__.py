"""The HTML report: its content (computed) and its page (written)."""
