# cdi::observer — see issue: momentum observers (filled in by the observer work).
