# Unit tests of plant/.
