from wow_cli.main import main

main()
