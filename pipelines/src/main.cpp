// labelmesh command-line interface (being built).
int main() { return 0; }
