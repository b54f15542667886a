# command-line tests register here
