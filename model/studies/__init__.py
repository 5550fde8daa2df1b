"""The seed's studies of chapter 4.1 and their report figures."""
