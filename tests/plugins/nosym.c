/* A shared object that is not a vmflow plugin: no entry symbol. */
int vmflow_test_nosym(void);
int vmflow_test_nosym(void) { return 1; }
