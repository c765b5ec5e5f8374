"""matplotlib figures of results (imported only by the commands that draw)."""
