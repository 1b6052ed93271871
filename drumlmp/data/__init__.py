"""The accuracy studies' small result tables that ``drumlmp info`` reads (drumlmp.accuracy),
shipped with the package: copies of the files of the same name in runs/results/, which the
benchmarks write (tests/test_accuracy.py keeps each copy equal to its source)."""
