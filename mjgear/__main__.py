from mjgear.cli import main

raise SystemExit(main())
