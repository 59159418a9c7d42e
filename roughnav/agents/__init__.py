"""Learning agents: SB3 factories, exploration schedules, and the papers' own algorithms."""
