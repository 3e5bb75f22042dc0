"""The pvhdet test suite; its folders mirror src/pvhdet."""
