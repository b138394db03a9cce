"""Results: recovered physical quantities, the result object and its files."""
